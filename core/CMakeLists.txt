add_library(figurine_core
  src/status.cpp
  src/file_io.cpp
  src/mesh.cpp
)
add_library(figurine::core ALIAS figurine_core)
target_include_directories(figurine_core PUBLIC include)
target_link_libraries(figurine_core PUBLIC glm::glm)
