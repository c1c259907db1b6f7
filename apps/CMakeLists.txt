set(FIGURINE_APP_SOURCES
  figurine/main.cpp
  figurine/args.cpp
  figurine/cmd_fill.cpp
  figurine/cmd_pool_info.cpp
  figurine/cmd_import_makehuman.cpp
  figurine/cmd_build.cpp
  figurine/cmd_measure.cpp
  figurine/cmd_drape.cpp
)
if(FIGURINE_BUILD_ENGINE)
  list(APPEND FIGURINE_APP_SOURCES
    figurine/cmd_render.cpp
    figurine/cmd_view.cpp
    figurine/cmd_tryon.cpp
    figurine/cmd_animate.cpp
  )
endif()
add_executable(figurine ${FIGURINE_APP_SOURCES})
target_link_libraries(figurine PRIVATE figurine::core figurine::avatar figurine::cloth)
if(FIGURINE_BUILD_ENGINE)
  target_compile_definitions(figurine PRIVATE FIGURINE_HAVE_ENGINE=1)
  target_link_libraries(figurine PRIVATE figurine::engine)
endif()
