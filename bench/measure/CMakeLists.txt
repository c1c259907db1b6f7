# Measurement model: the accuracy report (5-fold cross-validation on the ANSUR II training files)
# and the fill throughput benchmark.
add_executable(measure_accuracy measure_accuracy.cpp)
target_link_libraries(measure_accuracy PRIVATE figurine::avatar)
target_compile_definitions(measure_accuracy PRIVATE FIGURINE_SHARED_DATA="${FIGURINE_SHARED_DATA}")

add_executable(bench_measure_fill bench_fill.cpp)
target_link_libraries(bench_measure_fill PRIVATE figurine::avatar benchmark::benchmark)
