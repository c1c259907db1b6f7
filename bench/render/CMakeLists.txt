# Offscreen renderer frame rate on lavapipe: build with -DFIGURINE_BUILD_BENCH=ON, run
#   build-bench/bench/render/bench_render          (Google Benchmark, malloc default vs tuned)
#   build-bench/bench/render/bench_render_probe    (one configuration, CPU split by thread)
if(TARGET figurine::engine)
  add_executable(bench_render render_bench.cpp)
  target_link_libraries(bench_render PRIVATE figurine::engine benchmark::benchmark)
  add_executable(bench_render_probe render_probe.cpp)
  target_link_libraries(bench_render_probe PRIVATE figurine::engine)
endif()
