# bench_animation: clip sampling, blending, local-to-model, CPU skinning (LBS vs DQS, 1 vs 2
# threads) on the default female pool figurine, BVH parsing and retargeting of a CMU file.
add_executable(bench_animation bench_animation.cpp)
target_link_libraries(bench_animation PRIVATE figurine::avatar benchmark::benchmark Threads::Threads)
target_compile_definitions(bench_animation PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FIGURINE_SHARED_DATA="${FIGURINE_SHARED_DATA}")
add_executable(anim_export anim_export.cpp)
target_link_libraries(anim_export PRIVATE figurine::avatar)
# motion_diag: which body parts garments penetrate or tunnel through during a clip (diagnosis; the
# `figurine animate` frame loop, no engine needed).
add_executable(motion_diag motion_diag.cpp
  ${CMAKE_SOURCE_DIR}/apps/figurine/animate_sim.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
target_include_directories(motion_diag PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
target_link_libraries(motion_diag PRIVATE figurine::avatar figurine::garment nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(motion_diag PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# bench_dressed_walk: per-frame stages of the dressed walk (the `figurine animate` frame loop + render).
if(FIGURINE_BUILD_ENGINE)
  add_executable(bench_dressed_walk bench_dressed_walk.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/animate_sim.cpp
    ${CMAKE_SOURCE_DIR}/apps/figurine/gpu/animate_render.cpp ${CMAKE_SOURCE_DIR}/apps/figurine/garment_glue.cpp)
  target_include_directories(bench_dressed_walk PRIVATE ${CMAKE_SOURCE_DIR}/apps/figurine)
  target_link_libraries(bench_dressed_walk PRIVATE figurine::avatar figurine::garment figurine::engine
    nlohmann_json::nlohmann_json benchmark::benchmark Threads::Threads)
  target_compile_definitions(bench_dressed_walk PRIVATE FIGURINE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
