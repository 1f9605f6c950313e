target_sources(lsvdag PRIVATE status.cpp version.cpp)
target_sources(lsvdag PRIVATE checksum.cpp)
