# Tests of the .lsvdag format: codecs, round trips, golden files, versioning,
# untrusted input, the writer, and the lsvdag-info / lsvdag-validate apps.

# Scenes and an independent model of the container, shared by the tests and
# the golden-file generator. Internal headers (core/, format/) are visible.
add_library(lsvdag_format_test_support STATIC support/scenes.cpp support/raw_file.cpp)
target_include_directories(lsvdag_format_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                             ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(lsvdag_format_test_support PUBLIC lsvdag::lsvdag zstd::libzstd_shared
                      PRIVATE $<BUILD_INTERFACE:lsvdag_warnings>)

set(LSVDAG_GOLDEN_DIR ${PROJECT_SOURCE_DIR}/format-spec/golden)

add_executable(lsvdag_format_tests codec_test.cpp roundtrip_test.cpp golden_test.cpp
                                   compat_test.cpp reader_test.cpp writer_test.cpp encoding_test.cpp
                                   compact_test.cpp cross_level_test.cpp)
target_link_libraries(lsvdag_format_tests PRIVATE lsvdag_format_test_support lsvdag_test_support GTest::gtest_main
                                                  $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_format_tests PRIVATE LSVDAG_GOLDEN_DIR="${LSVDAG_GOLDEN_DIR}")
gtest_discover_tests(lsvdag_format_tests DISCOVERY_TIMEOUT 60)


# Remakes format-spec/golden (never run by the tests, which read the
# committed files): cmake --build <dir> --target lsvdag-make-golden, then
#   <dir>/tests/format/lsvdag-make-golden format-spec/golden
add_executable(lsvdag-make-golden make_golden.cpp)
target_link_libraries(lsvdag-make-golden PRIVATE lsvdag_format_test_support
                                                 $<BUILD_INTERFACE:lsvdag_warnings>)
