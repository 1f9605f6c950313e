# OpenVDB import and export: round trips on generated grids, voxel-selection
# rules against brute force, determinism, bad input, and the shared .vdb files
# (skipped when the shared data folder is absent).
if(NOT DEFINED LSVDAG_SHARED_DATA_DIR)
  set(LSVDAG_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data"
      CACHE PATH "Folder of large real-world test inputs (optional)")
endif()
add_executable(lsvdag_vdb_tests vdb_test.cpp)
target_link_libraries(lsvdag_vdb_tests PRIVATE lsvdag_test_support lsvdag::io lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_vdb_tests
                           PRIVATE LSVDAG_SHARED_DATA_DIR="${LSVDAG_SHARED_DATA_DIR}")
gtest_discover_tests(lsvdag_vdb_tests TEST_PREFIX "vdb." DISCOVERY_TIMEOUT 60)
