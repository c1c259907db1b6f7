# GLSL compiled to SPIR-V at build time (see cmake/ and engine/).
