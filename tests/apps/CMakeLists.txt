# Command-line tests: they run the real figurine binary (tests/apps/*_test.cpp, one executable).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(sources)
  add_executable(test_apps ${sources} run_cli.cpp)
  target_include_directories(test_apps PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_apps PRIVATE figurine::core nlohmann_json::nlohmann_json
    GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_apps PRIVATE
    FIGURINE_BIN="$<TARGET_FILE:figurine>" FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    FIGURINE_BINARY_DIR="${CMAKE_BINARY_DIR}" FIGURINE_SHARED_DATA="${FIGURINE_SHARED_DATA}"
    $<$<BOOL:${FIGURINE_BUILD_ENGINE}>:FIGURINE_HAVE_ENGINE=1>)
  add_dependencies(test_apps figurine)
  gtest_discover_tests(test_apps DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT "${FIGURINE_TEST_ENV}")
endif()
