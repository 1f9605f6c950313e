target_sources(lsvdag PRIVATE dag.cpp)
target_sources(lsvdag PRIVATE diff.cpp)
