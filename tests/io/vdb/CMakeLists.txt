# The OpenVDB adapter: the pre-parser on bytes, import (round trips on
# generated grids, the voxel-selection rules against brute force, placement,
# determinism), files and export, bad input, and the real .vdb files of the
# benchmark data folder (skipped unless LSVDAG_DATA_DIR names it,
# tests/benchmarks/SOURCES.md).
add_executable(lsvdag_vdb_tests preparse_test.cpp import_test.cpp file_test.cpp shared_files_test.cpp)
target_link_libraries(lsvdag_vdb_tests PRIVATE lsvdag_test_support lsvdag::io lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_vdb_tests PRIVATE LSVDAG_DATA_DIR="${LSVDAG_DATA_DIR}")
gtest_discover_tests(lsvdag_vdb_tests TEST_PREFIX "io.vdb." DISCOVERY_TIMEOUT 60)

# The NanoVDB export, read back with NanoVDB's reader against the .vdb export.
add_executable(lsvdag_nanovdb_tests nanovdb_test.cpp)
target_link_libraries(lsvdag_nanovdb_tests PRIVATE lsvdag_test_support lsvdag::io lsvdag::lsvdag
                      lsvdag_nanovdb GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_nanovdb_tests PRIVATE
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc"
                           LSVDAG_DATA_DIR="${LSVDAG_DATA_DIR}")
gtest_discover_tests(lsvdag_nanovdb_tests TEST_PREFIX "io.vdb." DISCOVERY_TIMEOUT 60)
