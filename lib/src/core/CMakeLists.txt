target_sources(lsvdag PRIVATE status.cpp version.cpp file_io.cpp)
target_sources(lsvdag PRIVATE checksum.cpp)
