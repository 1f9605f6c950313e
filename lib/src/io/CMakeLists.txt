target_sources(lsvdag_io PRIVATE mesh_io.cpp)
target_sources(lsvdag_io PRIVATE svdag_io.cpp)
target_sources(lsvdag_io PRIVATE vdb_io.cpp)
