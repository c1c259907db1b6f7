# generate_pool: writes the default female/male pools (assets/pools/*.glb) and preview images.
add_executable(generate_pool main.cpp preview.cpp)
target_link_libraries(generate_pool PRIVATE figurine::avatar figurine::core)
