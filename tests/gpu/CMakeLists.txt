# lsvdag::gpu against DagView: the shaders' hits equal the CPU walk's on a
# real Vulkan implementation (CI: Mesa's lavapipe). Real models need
# LSVDAG_DATA_DIR (their test skips without it) and lsvdag-convert.
add_executable(lsvdag_gpu_tests gpu_test.cpp ${PROJECT_SOURCE_DIR}/tests/view/view_reference.cpp)
target_link_libraries(lsvdag_gpu_tests PRIVATE lsvdag_test_support lsvdag::gpu GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_gpu_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests
                                                    ${PROJECT_SOURCE_DIR}/lib/src)
set(gpu_defines LSVDAG_DATA_DIR="${LSVDAG_DATA_DIR}"
                LSVDAG_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/format-spec/golden")
if(TARGET lsvdag-convert)
  list(APPEND gpu_defines LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>")
  add_dependencies(lsvdag_gpu_tests lsvdag-convert)
endif()
target_compile_definitions(lsvdag_gpu_tests PRIVATE ${gpu_defines})
gtest_discover_tests(lsvdag_gpu_tests TEST_PREFIX "gpu." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 900)
