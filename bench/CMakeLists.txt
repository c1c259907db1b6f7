# Benchmarks, built with -DFIGURINE_BUILD_BENCH=ON (Google Benchmark); peers measured side by side.
find_package(benchmark REQUIRED)
