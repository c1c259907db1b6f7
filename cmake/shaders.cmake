# Build-time GLSL -> SPIR-V with glslangValidator (Vulkan 1.2 target). Each shader becomes a C
# header `<name>_<stage>.spv.h` holding `const uint32_t k<Name><Stage>Spv[]`, so the binaries carry
# their shaders and no .spv file is committed or looked up at run time.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# figurine_compile_shaders(TARGET <name> SOURCES <files...>): an INTERFACE target whose include
# directory holds the generated headers; depfiles make #include'd GLSL trigger rebuilds.
function(figurine_compile_shaders)
  cmake_parse_arguments(ARG "" "TARGET" "SOURCES" ${ARGN})
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spv)
  file(MAKE_DIRECTORY ${out_dir})
  set(outputs)
  foreach(src ${ARG_SOURCES})
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(name ${src} NAME_WE)
    get_filename_component(ext ${src} EXT)
    string(SUBSTRING ${ext} 1 -1 stage)
    string(SUBSTRING ${name} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${name} 1 -1 rest)
    string(SUBSTRING ${stage} 0 1 sfirst)
    string(TOUPPER ${sfirst} sfirst)
    string(SUBSTRING ${stage} 1 -1 srest)
    set(var "k${first}${rest}${sfirst}${srest}Spv")
    set(out ${out_dir}/${name}_${stage}.spv.h)
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 --quiet --vn ${var}
              --depfile ${out}.d -o ${out} ${abs}
      DEPENDS ${abs}
      DEPFILE ${out}.d
      COMMENT "glslang ${name}.${stage}"
      VERBATIM)
    list(APPEND outputs ${out})
  endforeach()
  add_custom_target(${ARG_TARGET}_build DEPENDS ${outputs})
  add_library(${ARG_TARGET} INTERFACE)
  add_dependencies(${ARG_TARGET} ${ARG_TARGET}_build)
  target_include_directories(${ARG_TARGET} INTERFACE ${out_dir})
endfunction()
