target_sources(lsvdag_io PRIVATE mesh_io.cpp)
