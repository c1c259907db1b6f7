# One GoogleTest executable per module (tests/<module>/*_test.cpp), registered with CTest.
include(GoogleTest)
set(FIGURINE_TEST_ENV "FIGURINE_SHARED_DATA=${FIGURINE_SHARED_DATA};FIGURINE_SOURCE_DIR=${CMAKE_SOURCE_DIR};FIGURINE_BINARY_DIR=${CMAKE_BINARY_DIR}")

# figurine_add_module_tests(NAME LIBS...): test_NAME from tests/NAME/*_test.cpp.
function(figurine_add_module_tests name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_${name} PRIVATE
    FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FIGURINE_BINARY_DIR="${CMAKE_BINARY_DIR}"
    FIGURINE_SHARED_DATA="${FIGURINE_SHARED_DATA}")
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT "${FIGURINE_TEST_ENV}")
endfunction()

figurine_add_module_tests(core figurine::core)
figurine_add_module_tests(avatar figurine::avatar)
figurine_add_module_tests(cloth figurine::cloth)
figurine_add_module_tests(garment figurine::garment)
if(FIGURINE_BUILD_ENGINE)
  # The engine tests also link avatar: the CPU-vs-GPU skinning agreement test poses a figurine with
  # the avatar LBS job (the engine itself never depends on avatar).
  figurine_add_module_tests(engine figurine::engine figurine::avatar)
endif()
# Command-line smoke tests (tests/apps/*.cmake or *_test.cpp driving the figurine binary).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt)
  add_subdirectory(apps)
endif()
