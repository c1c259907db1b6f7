# Offline generators and converters (deterministic; their outputs are committed). Each tool has its
# own folder with a CMakeLists.txt (tools/fit_measurements, tools/generate_pool, ...).
file(GLOB FIGURINE_TOOL_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${FIGURINE_TOOL_DIRS})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
