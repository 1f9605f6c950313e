# Read side (in lsvdag::reader) and write side. Each node encoding is a
# folder: format/svdag/ (its decoder, size and cursor read, its encoder
# writes) and format/compact/ (all on the read side: full validation
# re-encodes a compact file to check its canonical form).
target_sources(lsvdag_format PRIVATE decoder.cpp container_decoder.cpp section_decoder.cpp
                                     reader.cpp zstd_codec.cpp encoding.cpp
                                     svdag/decoder.cpp svdag/size.cpp
                                     compact/symmetry.cpp compact/cross_level.cpp compact/expand.cpp
                                     compact/encoder.cpp compact/decoder.cpp)
target_sources(lsvdag_format_write PRIVATE container.cpp encoder.cpp svdag/encoder.cpp)
