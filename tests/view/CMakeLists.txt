add_executable(lsvdag_view_tests view_reference.cpp query_test.cpp ray_test.cpp hostile_test.cpp
                                 cursor_test.cpp traversal_test.cpp encodings_test.cpp
                                 node_test.cpp)
target_link_libraries(lsvdag_view_tests PRIVATE lsvdag_test_support lsvdag_format_test_support
                      lsvdag::lsvdag GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_view_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(lsvdag_view_tests PRIVATE
                           LSVDAG_HOSTILE_DIR="${PROJECT_SOURCE_DIR}/tests/data/hostile")
gtest_discover_tests(lsvdag_view_tests TEST_PREFIX "view." DISCOVERY_TIMEOUT 60)

# lsvdag::reader alone links: the view does not need the format's write side.
add_executable(lsvdag_reader_only_tests reader_link_test.cpp)
target_link_libraries(lsvdag_reader_only_tests PRIVATE lsvdag::reader GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
gtest_discover_tests(lsvdag_reader_only_tests TEST_PREFIX "view." DISCOVERY_TIMEOUT 60)
