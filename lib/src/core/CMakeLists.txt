target_sources(lsvdag PRIVATE status.cpp version.cpp atomic_file.cpp)
target_sources(lsvdag PRIVATE checksum.cpp)
