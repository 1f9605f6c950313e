# A separate project that uses an installed liblsvdag through its config
# package, exactly as an engine would.
cmake_minimum_required(VERSION 3.20)
project(lsvdag_consumer LANGUAGES CXX)
find_package(lsvdag 0.1 REQUIRED)
add_executable(lsvdag-consumer main.cpp)
target_link_libraries(lsvdag-consumer PRIVATE lsvdag::lsvdag lsvdag::io)
