add_executable(lsvdag_build_tests build_test.cpp voxelizer_test.cpp mesh_fit_test.cpp)
target_link_libraries(lsvdag_build_tests PRIVATE lsvdag_test_support lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_build_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_build_tests TEST_PREFIX "build." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_spill_tests spill_test.cpp)
target_link_libraries(lsvdag_spill_tests PRIVATE lsvdag_test_support lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_spill_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_spill_tests TEST_PREFIX "build." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_voxelizer_spans_tests voxelizer_spans_test.cpp)
target_link_libraries(lsvdag_voxelizer_spans_tests PRIVATE lsvdag_test_support lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_voxelizer_spans_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_voxelizer_spans_tests TEST_PREFIX "build." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_distributed_tests distributed_test.cpp)
target_link_libraries(lsvdag_distributed_tests PRIVATE lsvdag_test_support lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_distributed_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_distributed_tests TEST_PREFIX "build." DISCOVERY_TIMEOUT 60)
