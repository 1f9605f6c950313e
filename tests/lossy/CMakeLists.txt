add_executable(lsvdag_lossy_tests lossy_units_test.cpp lossy_pass_test.cpp rate_distortion_test.cpp
                                  transform_merges_test.cpp distributed_lossy_test.cpp)
target_link_libraries(lsvdag_lossy_tests PRIVATE lsvdag_test_support lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_lossy_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_lossy_tests TEST_PREFIX "lossy." DISCOVERY_TIMEOUT 60)
add_executable(lsvdag_mcl_tests markov_clustering_test.cpp)
target_link_libraries(lsvdag_mcl_tests PRIVATE lsvdag_test_support lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_mcl_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_mcl_tests TEST_PREFIX "lossy." DISCOVERY_TIMEOUT 60)
