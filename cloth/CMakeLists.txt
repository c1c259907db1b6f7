# Fabric -> instance -> solver. Depends on core and GLM only; knows nothing of avatars.
add_library(figurine_cloth INTERFACE)
add_library(figurine::cloth ALIAS figurine_cloth)
target_include_directories(figurine_cloth INTERFACE include)
target_link_libraries(figurine_cloth INTERFACE figurine::core)
