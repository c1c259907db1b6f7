# Individual figurine build (Grabbe 2003 §4): full build, slider updates and stage timings.
add_executable(bench_figurine bench_figurine.cpp)
target_link_libraries(bench_figurine PRIVATE figurine::avatar benchmark::benchmark)
target_compile_definitions(bench_figurine PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
