target_sources(lsvdag_view PRIVATE view.cpp file_nodes.cpp)
# The ray walk's arithmetic is specified operation by operation, so that the
# GPU traversal (shaders/) gives the same hits: no fused multiply-adds.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(lsvdag_view PRIVATE -ffp-contract=off)
endif()
