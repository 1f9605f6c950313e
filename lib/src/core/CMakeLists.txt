target_sources(lsvdag_core PRIVATE status.cpp version.cpp file_io.cpp mapped_file.cpp spill_file.cpp
                                   checksum.cpp text.cpp byte_source.cpp collectives.cpp)
