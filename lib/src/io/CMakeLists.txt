# Bytes to structure, without Draco or OpenVDB (lsvdag_io_parsers).
target_sources(lsvdag_io_parsers PRIVATE mesh/gltf_scan.cpp mesh/json.cpp mesh/mesh_text.cpp mesh/obj.cpp
                                         mesh/ply.cpp mesh/stl.cpp
                                         vdb/mask_blocks.cpp vdb/preparse.cpp)
# The adapters over Draco and OpenVDB, the paper tool's files and the scene reader.
target_sources(lsvdag_io_module PRIVATE mesh/draco.cpp mesh/gltf.cpp mesh/read_mesh.cpp paper_compact_decode.cpp
                                        paper_compact_encode.cpp
                                        paper_tool.cpp scene_io.cpp svdag_io.cpp
                                        vdb/nanovdb_export.cpp vdb/trial_read.cpp vdb/vdb_export.cpp
                                        vdb/vdb_import.cpp)
