# GLSL compiled to SPIR-V at build time (cmake/shaders.cmake); the engine embeds the results.
include(shaders)
figurine_compile_shaders(TARGET figurine_shaders SOURCES
  mesh.vert mesh.frag shadow.vert line.vert line.frag)
