# Offscreen renderer frame rate on lavapipe: build with -DFIGURINE_BUILD_BENCH=ON, run
#   build-bench/bench/render/bench_render
if(TARGET figurine::engine)
  add_executable(bench_render render_bench.cpp)
  target_link_libraries(bench_render PRIVATE figurine::engine benchmark::benchmark)
endif()
