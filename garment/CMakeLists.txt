# Garments as sewing patterns: panels, seams, grading, meshing, placement and fit. Depends on cloth
# and core only; the body arrives as plain data.
file(GLOB FIGURINE_GARMENT_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_garment STATIC ${FIGURINE_GARMENT_SOURCES})
add_library(figurine::garment ALIAS figurine_garment)
target_include_directories(figurine_garment PUBLIC include PRIVATE src)
target_link_libraries(figurine_garment PUBLIC figurine::cloth figurine::core PRIVATE nlohmann_json::nlohmann_json)
