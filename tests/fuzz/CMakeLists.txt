# libFuzzer targets, one per entry point that reads untrusted bytes. Built
# with clang and -DLSVDAG_BUILD_FUZZERS=ON, which also instruments the library
# itself (see the top-level CMakeLists.txt); docs/fuzzing.md says how to run
# them. Each target's seed corpus is tests/fuzz/corpus/<name>/ (and, where
# noted, committed golden files).
#
# lsvdag_fuzzer(<name> SOURCES <file>... LIBS <target>...)
function(lsvdag_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(lsvdag_fuzz_${name} ${F_SOURCES})
  target_link_options(lsvdag_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(lsvdag_fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(lsvdag_fuzz_${name} PRIVATE ${F_LIBS} lsvdag_warnings)
  set_property(GLOBAL APPEND PROPERTY LSVDAG_FUZZERS lsvdag_fuzz_${name})
endfunction()

# The .lsvdag decoders: decodeFile, decodeFileInfo, both validation modes.
lsvdag_fuzzer(lsvdag_decode SOURCES fuzz_lsvdag_decode.cpp LIBS lsvdag::lsvdag)
if(LSVDAG_BUILD_IO)
  # The paper tool's .svdag importer.
  lsvdag_fuzzer(svdag_import SOURCES fuzz_svdag_import.cpp LIBS lsvdag::io)
  # The paper tool's .esvdag and .ssvdag importer.
  lsvdag_fuzzer(paper_compact_import SOURCES fuzz_paper_compact_import.cpp LIBS lsvdag::io)
  # The glTF reader: the checks and sanitized copy of lsvdag_io_parsers, then
  # Draco's scene io on that copy.
  lsvdag_fuzzer(gltf_read SOURCES fuzz_gltf_read.cpp LIBS lsvdag::io)
  # The OBJ, PLY and .drc readers through Draco's decoders.
  lsvdag_fuzzer(draco_read SOURCES fuzz_draco_read.cpp LIBS lsvdag::io)
endif()

# The adapters' parsers of untrusted bytes that run before Draco or OpenVDB
# (lsvdag_io_parsers, without either library): the OBJ, PLY and STL readers
# and the .vdb pre-parser.
if(TARGET lsvdag_io_parsers)
  lsvdag_fuzzer(obj_scan SOURCES fuzz_obj_scan.cpp LIBS lsvdag_io_parsers lsvdag::lsvdag)
  lsvdag_fuzzer(ply_scan SOURCES fuzz_ply_scan.cpp LIBS lsvdag_io_parsers lsvdag::lsvdag)
  lsvdag_fuzzer(stl_read SOURCES fuzz_stl_read.cpp LIBS lsvdag_io_parsers lsvdag::lsvdag)
  lsvdag_fuzzer(vdb_preparse SOURCES fuzz_vdb_preparse.cpp LIBS lsvdag_io_parsers lsvdag::lsvdag)
endif()

# The read-only view: DagView::fromEncoded and every query on what it opens.
lsvdag_fuzzer(view SOURCES fuzz_view.cpp LIBS lsvdag::lsvdag)

get_property(_lsvdag_fuzzers GLOBAL PROPERTY LSVDAG_FUZZERS)
add_custom_target(lsvdag_fuzzers DEPENDS ${_lsvdag_fuzzers})
