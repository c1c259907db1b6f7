# Measurements -> skeleton -> individualized skinned mesh. Depends on core and GLM only.
add_library(figurine_avatar INTERFACE)
add_library(figurine::avatar ALIAS figurine_avatar)
target_include_directories(figurine_avatar INTERFACE include)
target_link_libraries(figurine_avatar INTERFACE figurine::core)
