# The shaders (lib/shaders/cast_<encoding>.comp) compiled to SPIR-V headers.
set(shader_dir ${PROJECT_SOURCE_DIR}/lib/shaders)
file(GLOB shader_includes CONFIGURE_DEPENDS ${shader_dir}/*.glsl)
set(spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${spirv_dir})
set(spirv_headers)
foreach(encoding svdag compact symmetric compact_cross symmetric_cross)
  set(out ${spirv_dir}/cast_${encoding}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${LSVDAG_GLSLANG} -V --target-env vulkan1.1 --vn lsvdag_spirv_${encoding} -o ${out}
            ${shader_dir}/cast_${encoding}.comp
    DEPENDS ${shader_dir}/cast_${encoding}.comp ${shader_includes}
    COMMENT "SPIR-V of cast_${encoding}.comp"
    VERBATIM)
  list(APPEND spirv_headers ${out})
endforeach()
add_custom_target(lsvdag_gpu_spirv DEPENDS ${spirv_headers})
add_dependencies(lsvdag_gpu_module lsvdag_gpu_spirv)
target_sources(lsvdag_gpu_module PRIVATE ray_caster.cpp level_rows.cpp spirv.cpp)
target_include_directories(lsvdag_gpu_module PRIVATE ${spirv_dir})
target_link_libraries(lsvdag_gpu_module PRIVATE Vulkan::Vulkan)
