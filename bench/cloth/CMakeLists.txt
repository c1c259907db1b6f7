# bench_cloth: the cloth solver against Bullet's soft bodies (BulletSoftBody from libbullet-dev,
# single precision, found with pkg-config) in the same run. `bench_cloth --json` prints the scene
# table of bench/README.md; without --json it runs the Google Benchmark timings.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FIGURINE_BULLET REQUIRED IMPORTED_TARGET bullet)
add_executable(bench_cloth bench_cloth.cpp scenes.cpp bullet_scenes.cpp)
target_link_libraries(bench_cloth PRIVATE figurine::cloth benchmark::benchmark PkgConfig::FIGURINE_BULLET
  nlohmann_json::nlohmann_json Threads::Threads)
