find_package(draco REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)  # Draco's scene headers (the glTF tests)
# The mesh readers, one file per format (tests/io/mesh), the sample mesh and
# the scene reader.
add_executable(lsvdag_io_tests mesh/mesh_test_support.cpp mesh/read_mesh_test.cpp mesh/obj_test.cpp
                               mesh/ply_test.cpp mesh/stl_test.cpp mesh/draco_test.cpp
                               mesh/gltf_test.cpp sample_mesh_test.cpp scene_io_test.cpp)
target_link_libraries(lsvdag_io_tests PRIVATE lsvdag_test_support lsvdag::io lsvdag::lsvdag draco::draco
                      Eigen3::Eigen GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_include_directories(lsvdag_io_tests PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
target_compile_definitions(lsvdag_io_tests PRIVATE LSVDAG_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(lsvdag_io_tests TEST_PREFIX "io." DISCOVERY_TIMEOUT 60)
add_subdirectory(vdb)
add_subdirectory(svdag)
