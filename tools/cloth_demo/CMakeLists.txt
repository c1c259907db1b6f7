# cloth_demo: runs a cloth scene with the cloth solver and writes it as .glb (body + cloth), for
# docs/images renders via `figurine render`.
add_executable(cloth_demo main.cpp)
target_link_libraries(cloth_demo PRIVATE figurine::cloth figurine::core)
