# Benchmarks, built with -DFIGURINE_BUILD_BENCH=ON (Google Benchmark); peers measured side by side.
# Each area has its own folder with a CMakeLists.txt (bench/measure, bench/render, bench/cloth, ...).
find_package(benchmark REQUIRED)
file(GLOB FIGURINE_BENCH_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${FIGURINE_BENCH_DIRS})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
