# Helpers shared by the test suites: an independent brute-force voxelizer,
# voxel-set and Dag comparison, deterministic random numbers, temp dirs.
add_library(lsvdag_test_support STATIC gltf_writer.cpp reference_voxelizer.cpp test_support.cpp thread_communicator.cpp
                                       run_app.cpp)
target_include_directories(lsvdag_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests
                                                      ${PROJECT_SOURCE_DIR}/lib/src)
target_link_libraries(lsvdag_test_support PUBLIC lsvdag::lsvdag GTest::gmock GTest::gtest
                      PRIVATE $<BUILD_INTERFACE:lsvdag_warnings>)
# The brute-force reference visits every voxel for every triangle; keep it
# fast in Debug and sanitizer builds too.
set_source_files_properties(reference_voxelizer.cpp PROPERTIES COMPILE_OPTIONS -O2)

# The injected I/O layer of the fault tests, loaded into a tool with
# LD_PRELOAD (io_faults.cpp says how it is driven). Not instrumented: it runs
# before the sanitizer runtime of an instrumented tool is set up.
add_library(lsvdag_io_faults MODULE io_faults.cpp)
target_compile_options(lsvdag_io_faults PRIVATE -fno-sanitize=all)
target_link_libraries(lsvdag_io_faults PRIVATE ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:lsvdag_warnings>)
