add_executable(lsvdag_view_tests view_reference.cpp query_test.cpp ray_test.cpp hostile_test.cpp)
target_link_libraries(lsvdag_view_tests PRIVATE lsvdag_test_support lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_view_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
gtest_discover_tests(lsvdag_view_tests TEST_PREFIX "view." DISCOVERY_TIMEOUT 60)
