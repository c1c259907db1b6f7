# Fabric -> instance -> solver; knows nothing of avatars. Depends on core and GLM only.
file(GLOB FIGURINE_CLOTH_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(figurine_cloth STATIC ${FIGURINE_CLOTH_SOURCES})
add_library(figurine::cloth ALIAS figurine_cloth)
target_include_directories(figurine_cloth PUBLIC include PRIVATE src)
target_link_libraries(figurine_cloth PUBLIC figurine::core)
# The solver's batched projections vectorise sqrt/div only without errno semantics (nothing here
# reads errno). Kept private so that users of the library are unaffected.
target_compile_options(figurine_cloth PRIVATE -fno-math-errno)
