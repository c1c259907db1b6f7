# Measurements -> skeleton -> individualized skinned mesh. Depends on core and GLM only.
file(GLOB FIGURINE_AVATAR_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_avatar STATIC ${FIGURINE_AVATAR_SOURCES})
add_library(figurine::avatar ALIAS figurine_avatar)
target_include_directories(figurine_avatar PUBLIC include PRIVATE src)
target_link_libraries(figurine_avatar PUBLIC figurine::core PRIVATE nlohmann_json::nlohmann_json)
