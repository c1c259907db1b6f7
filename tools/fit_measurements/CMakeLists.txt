# fit_measurements: regenerates avatar/src/measurement_tables.inc from the ANSUR II training files.
add_executable(fit_measurements fit_measurements.cpp)
target_link_libraries(fit_measurements PRIVATE figurine::avatar)
target_compile_definitions(fit_measurements PRIVATE
  FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FIGURINE_SHARED_DATA="${FIGURINE_SHARED_DATA}")
