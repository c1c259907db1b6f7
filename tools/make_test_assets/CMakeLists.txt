# Generates the small committed render test assets (tests/data/render/*.glb) by code:
#   build/.../tools/make_test_assets/make_test_assets tests/data/render
add_executable(make_test_assets main.cpp)
target_link_libraries(make_test_assets PRIVATE figurine::core glm::glm)
