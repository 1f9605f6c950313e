cmake_minimum_required(VERSION 3.20)
project(lsvdag VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LSVDAG_BUILD_IO "Build lsvdag::io (mesh loading via Draco)" ON)
option(LSVDAG_BUILD_APPS "Build the command-line apps" ON)
option(LSVDAG_BUILD_TESTS "Build the test suite" ON)
option(LSVDAG_WERROR "Treat warnings as errors" OFF)
set(LSVDAG_DATA_DIR "" CACHE PATH
    "Benchmark data folder (tests/benchmarks/SOURCES.md); the tests that read it skip without it")
option(LSVDAG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LSVDAG_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; instruments everything)" OFF)
set(LSVDAG_BUILD_GPU AUTO CACHE STRING
    "Build lsvdag::gpu (compute shaders through Vulkan): ON, OFF, or AUTO (when Vulkan's headers and glslangValidator are found)")
set(LSVDAG_BUILD_MPI AUTO CACHE STRING
    "Build lsvdag::mpi and lsvdag-convert's build across MPI ranks: ON, OFF, or AUTO (when an MPI implementation is found)")
set(LSVDAG_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python module (python/): ON, OFF, or AUTO (when pybind11 and Python 3 with numpy are found)")

include(GNUInstallDirs)

if(LSVDAG_SANITIZE OR LSVDAG_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(LSVDAG_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LSVDAG_BUILD_FUZZERS needs clang (e.g. CXX=clang++-14)")
  endif()
  # The library is instrumented for coverage too, not only the harnesses.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings apply to our own targets only.
add_library(lsvdag_warnings INTERFACE)
target_compile_options(lsvdag_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
if(LSVDAG_WERROR)
  target_compile_options(lsvdag_warnings INTERFACE -Werror)
endif()

find_package(Threads REQUIRED)
find_package(zstd REQUIRED)

add_subdirectory(lib)
if(LSVDAG_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()
if(LSVDAG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LSVDAG_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

# The Python module needs the apps' conversion code, and no sanitizer (the
# interpreter is not instrumented).
if(LSVDAG_BUILD_APPS AND LSVDAG_BUILD_IO AND NOT LSVDAG_BUILD_PYTHON STREQUAL "OFF"
   AND NOT LSVDAG_SANITIZE AND NOT LSVDAG_BUILD_FUZZERS)
  # Debian's interpreter (/usr/bin/python3) sees Debian's numpy and pytest.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  if(LSVDAG_BUILD_PYTHON STREQUAL "ON")
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
    find_package(pybind11 CONFIG REQUIRED)
  else()
    find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
    if(Python3_FOUND)
      find_package(pybind11 CONFIG)
    endif()
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "Python module not built: pybind11 or Python 3 with numpy not found")
  endif()
endif()
