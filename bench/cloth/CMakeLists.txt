# bench_cloth: the cloth solver against Bullet's soft bodies (BulletSoftBody from libbullet-dev,
# single precision, found with pkg-config) in the same run. `bench_cloth --json` prints the scene
# table of bench/README.md; without --json it runs the Google Benchmark timings.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FIGURINE_BULLET REQUIRED IMPORTED_TARGET bullet)
add_executable(bench_cloth bench_cloth.cpp scenes.cpp bullet_scenes.cpp)
target_link_libraries(bench_cloth PRIVATE figurine::cloth benchmark::benchmark PkgConfig::FIGURINE_BULLET
  nlohmann_json::nlohmann_json Threads::Threads)

# bench_garment_frames: a garment draped on the figurine timed over many settled frames (the rest
# test disabled), with a hash of the final positions and perf control (bench/cloth/profile_garment.sh).
add_executable(bench_garment_frames garment_frames.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(bench_garment_frames PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_compile_definitions(bench_garment_frames PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(bench_garment_frames PRIVATE figurine::garment figurine::avatar figurine::core)
