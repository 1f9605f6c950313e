target_sources(lsvdag PRIVATE status.cpp version.cpp)
