# Vulkan renderer (offscreen on lavapipe, GLFW window). No Vk* type in public headers; GLFW only in
# src/window_glfw.cpp; shaders embedded from shaders/ (compiled at build time).
find_package(Vulkan REQUIRED)
find_package(glfw3 REQUIRED)
find_path(FIGURINE_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
file(GLOB FIGURINE_ENGINE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_engine STATIC ${FIGURINE_ENGINE_SOURCES})
add_library(figurine::engine ALIAS figurine_engine)
target_include_directories(figurine_engine PUBLIC include PRIVATE src)
target_include_directories(figurine_engine SYSTEM PRIVATE ${FIGURINE_STB_INCLUDE_DIR})
target_link_libraries(figurine_engine PUBLIC figurine::core glm::glm
  PRIVATE Vulkan::Vulkan glfw figurine_shaders Threads::Threads)
