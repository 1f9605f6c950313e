# Tools that (re)generate test data. Built, never run by the tests.
find_package(draco REQUIRED)
add_executable(lsvdag_make_sample_mesh make_sample_mesh.cpp)
target_link_libraries(lsvdag_make_sample_mesh PRIVATE draco::draco $<BUILD_INTERFACE:lsvdag_warnings>)
