# Vulkan renderer (offscreen on lavapipe, GLFW window). No Vk* type in public headers.
add_library(figurine_engine INTERFACE)
add_library(figurine::engine ALIAS figurine_engine)
target_include_directories(figurine_engine INTERFACE include)
target_link_libraries(figurine_engine INTERFACE figurine::core)
