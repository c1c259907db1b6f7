# bench_garment: each shipped garment draped on a figurine (default: the female pool's base member,
# or the FIGURINE.glb given as first argument): wall time and frames to rest, ms per frame once
# draped, penetration statistics. Uses the app's figurine → body glue (apps/figurine/garment_glue.cpp).
add_executable(bench_garment bench_garment.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(bench_garment PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_compile_definitions(bench_garment PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(bench_garment PRIVATE figurine::garment figurine::avatar figurine::core nlohmann_json::nlohmann_json)

# garment_diag: shape diagnosis of one drape (open boundary loops, top edge, deepest and fastest
# particles, fit report).
add_executable(garment_diag garment_diag.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(garment_diag PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_compile_definitions(garment_diag PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(garment_diag PRIVATE figurine::garment figurine::avatar figurine::core nlohmann_json::nlohmann_json)

# layer_diag: an outer garment draped on the body alone and over an inner one (layering check).
add_executable(layer_diag layer_diag.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(layer_diag PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_compile_definitions(layer_diag PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(layer_diag PRIVATE figurine::garment figurine::avatar figurine::core nlohmann_json::nlohmann_json)

# fit_check: verdicts, penetration and layer penetration of garments under given drape settings
# (the quality gate for the drape's speed settings: substeps, self-collision, edge).
add_executable(fit_check fit_check.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(fit_check PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_compile_definitions(fit_check PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(fit_check PRIVATE figurine::garment figurine::avatar figurine::core nlohmann_json::nlohmann_json)
