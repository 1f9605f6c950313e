target_sources(lsvdag PRIVATE status.cpp version.cpp file_io.cpp spill_file.cpp)
target_sources(lsvdag PRIVATE checksum.cpp)
