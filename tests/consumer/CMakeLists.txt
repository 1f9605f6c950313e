# A separate project that uses an installed liblsvdag through its config
# package, exactly as an engine would. With lsvdag::gpu installed it also
# casts the ray on the GPU, and compiles the installed shaders as an engine
# with its own pipeline would; with lsvdag::mpi, builds through an MPI communicator.
cmake_minimum_required(VERSION 3.20)
project(lsvdag_consumer LANGUAGES CXX)
find_package(lsvdag 0.1 REQUIRED)
add_executable(lsvdag-consumer main.cpp)
target_link_libraries(lsvdag-consumer PRIVATE lsvdag::lsvdag lsvdag::io)
if(lsvdag_mpi_FOUND)
  target_link_libraries(lsvdag-consumer PRIVATE lsvdag::mpi)
  target_compile_definitions(lsvdag-consumer PRIVATE CONSUMER_MPI=1)
endif()
if(lsvdag_gpu_FOUND)
  target_link_libraries(lsvdag-consumer PRIVATE lsvdag::gpu)
  target_compile_definitions(lsvdag-consumer PRIVATE CONSUMER_GPU=1)
  find_program(GLSLANG glslangValidator REQUIRED)
  get_filename_component(prefix "${lsvdag_DIR}/../../.." ABSOLUTE)
  foreach(encoding svdag compact symmetric compact_cross symmetric_cross)
    add_custom_command(TARGET lsvdag-consumer POST_BUILD
                       COMMAND ${GLSLANG} -V --target-env vulkan1.1 -o cast_${encoding}.spv
                               ${prefix}/share/lsvdag/shaders/cast_${encoding}.comp
                       COMMENT "compiling the installed cast_${encoding}.comp" VERBATIM)
  endforeach()
endif()
