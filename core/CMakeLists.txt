# Leaf library: Status/Result, mesh data, file I/O, the glTF document model.
file(GLOB FIGURINE_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_core STATIC ${FIGURINE_CORE_SOURCES})
add_library(figurine::core ALIAS figurine_core)
target_include_directories(figurine_core PUBLIC include PRIVATE src)
target_link_libraries(figurine_core PUBLIC glm::glm)
# glTF I/O on tinygltf (a shared library on Debian); tinygltf and nlohmann stay private.
find_path(FIGURINE_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
target_include_directories(figurine_core SYSTEM PRIVATE ${FIGURINE_STB_INCLUDE_DIR})
target_link_libraries(figurine_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
