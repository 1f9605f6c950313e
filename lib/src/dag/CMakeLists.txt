target_sources(lsvdag PRIVATE dag.cpp)
