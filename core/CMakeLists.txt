# Leaf library: Status/Result, mesh data, file I/O, the glTF document model.
file(GLOB FIGURINE_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_core STATIC ${FIGURINE_CORE_SOURCES})
add_library(figurine::core ALIAS figurine_core)
target_include_directories(figurine_core PUBLIC include PRIVATE src)
target_link_libraries(figurine_core PUBLIC glm::glm)
