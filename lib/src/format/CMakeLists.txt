target_sources(lsvdag PRIVATE container.cpp decoder.cpp encoder.cpp reader.cpp
                              zstd_codec.cpp)
