target_sources(lsvdag_builder PRIVATE build.cpp distributed.cpp level_tables.cpp voxel_list_source.cpp mesh_source.cpp)
