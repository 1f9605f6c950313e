# The library's modules are object-library targets along the edges of
# docs/architecture.md ("Modules and dependency rules"). A module's internal
# headers are included as "<module>/<file>.h"; each module target sees only
# its own folder and the folders of the modules it may use, so an include that
# points up a layer fails to compile.
#
# Installed libraries, each self-contained (link one of the first two):
#   lsvdag::reader  core + dag + format (read side) + view: what an engine
#                   links; needs zstd and xxhash only
#   lsvdag::lsvdag  reader + format (write side) + builder + lossy
#   lsvdag::io      adapters (meshes via Draco, OpenVDB, paper-tool files)

set(LSVDAG_MODULE_INCLUDE_ROOT ${CMAKE_CURRENT_BINARY_DIR}/module-include)

# Shared libraries export the API marked LSVDAG_API (lsvdag/api.h) and
# nothing else. (Static builds keep the default: the tests use internals.)
function(lsvdag_hide_internals target)
  if(BUILD_SHARED_LIBS)
    set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden
                                               VISIBILITY_INLINES_HIDDEN ON)
  endif()
endfunction()

# lsvdag_module(<target> FOLDER <folder> [USES <module target>...])
# An object library over lib/src/<folder>, whose headers are reachable as
# "<folder>/x.h" by the targets that link it, and only by them.
function(lsvdag_module target)
  cmake_parse_arguments(M "" "FOLDER" "USES" ${ARGN})
  set(inc ${LSVDAG_MODULE_INCLUDE_ROOT}/${M_FOLDER})
  file(MAKE_DIRECTORY ${inc})
  if(NOT EXISTS ${inc}/${M_FOLDER})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/src/${M_FOLDER} ${inc}/${M_FOLDER} SYMBOLIC)
  endif()
  # <target>_headers: the module's include path and those of the modules it uses.
  add_library(${target}_headers INTERFACE)
  target_include_directories(${target}_headers INTERFACE ${inc} ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(${target}_headers INTERFACE cxx_std_17)
  foreach(u ${M_USES})
    target_link_libraries(${target}_headers INTERFACE ${u}_headers)
  endforeach()
  add_library(${target} OBJECT)
  target_link_libraries(${target} PUBLIC ${target}_headers PRIVATE lsvdag_warnings)
  lsvdag_hide_internals(${target})
endfunction()

# The layers, bottom up. Each module's CMakeLists.txt lists its sources.
lsvdag_module(lsvdag_core FOLDER core)
target_link_libraries(lsvdag_core PUBLIC Threads::Threads PRIVATE zstd::libzstd_shared)
target_compile_definitions(lsvdag_core PRIVATE LSVDAG_VERSION_STRING="${PROJECT_VERSION}")
lsvdag_module(lsvdag_dag FOLDER dag USES lsvdag_core)
lsvdag_module(lsvdag_format FOLDER format USES lsvdag_dag lsvdag_core)
target_link_libraries(lsvdag_format PRIVATE zstd::libzstd_shared)
lsvdag_module(lsvdag_view FOLDER view USES lsvdag_format lsvdag_dag lsvdag_core)
target_link_libraries(lsvdag_view PRIVATE zstd::libzstd_shared)
lsvdag_module(lsvdag_builder FOLDER builder USES lsvdag_dag lsvdag_core)
lsvdag_module(lsvdag_lossy FOLDER lossy USES lsvdag_format lsvdag_dag lsvdag_core)

# The format module has a read side (in the reader) and a write side; both
# see the same headers, so they are one module in two object libraries.
add_library(lsvdag_format_write_headers INTERFACE)
target_link_libraries(lsvdag_format_write_headers INTERFACE lsvdag_format_headers)
add_library(lsvdag_format_write OBJECT)
target_link_libraries(lsvdag_format_write PUBLIC lsvdag_format_headers
                      PRIVATE lsvdag_warnings zstd::libzstd_shared)
lsvdag_hide_internals(lsvdag_format_write)

add_subdirectory(src/core)
add_subdirectory(src/dag)
add_subdirectory(src/format)
add_subdirectory(src/view)
add_subdirectory(src/builder)
add_subdirectory(src/lossy)

set(lsvdag_reader_modules lsvdag_core lsvdag_dag lsvdag_format lsvdag_view)
set(lsvdag_full_modules ${lsvdag_reader_modules} lsvdag_format_write lsvdag_builder lsvdag_lossy)

# lsvdag_library(<target> EXPORT <name> MODULES <module target>...)
function(lsvdag_library target)
  cmake_parse_arguments(L "" "EXPORT" "MODULES" ${ARGN})
  add_library(${target})
  add_library(lsvdag::${L_EXPORT} ALIAS ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${target} EXPORT_NAME ${L_EXPORT})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  foreach(m ${L_MODULES})
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:${m}>)
  endforeach()
  target_link_libraries(${target} PUBLIC Threads::Threads PRIVATE zstd::libzstd_shared)
endfunction()

lsvdag_library(lsvdag_reader EXPORT reader MODULES ${lsvdag_reader_modules})
lsvdag_library(lsvdag EXPORT lsvdag MODULES ${lsvdag_full_modules})
set_target_properties(lsvdag PROPERTIES OUTPUT_NAME lsvdag)
# Inside the build tree (tests, apps, io), lsvdag also carries the internal
# headers of every module it contains.
foreach(m ${lsvdag_full_modules})
  target_link_libraries(lsvdag PUBLIC $<BUILD_INTERFACE:${m}_headers>)
endforeach()

if(LSVDAG_BUILD_IO)
  find_package(draco REQUIRED)
  # OpenVDB's CMake find modules ship with libopenvdb-dev; TBB comes from its own config package.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
  find_package(TBB CONFIG REQUIRED)
  # FindOpenVDB sets BUILD_SHARED_LIBS ON in the caller's scope; keep ours.
  set(_lsvdag_had_shared_libs_setting "${BUILD_SHARED_LIBS}")
  find_package(OpenVDB REQUIRED)
  set(BUILD_SHARED_LIBS "${_lsvdag_had_shared_libs_setting}")
  # NanoVDB is header-only (Debian: libnanovdb-dev); the .nvdb export needs
  # its headers, and so do the tests that read .nvdb files back.
  find_path(NANOVDB_INCLUDE_DIR nanovdb/NanoVDB.h DOC "Folder holding nanovdb/NanoVDB.h")
  if(NOT NANOVDB_INCLUDE_DIR)
    message(FATAL_ERROR "NanoVDB's headers (nanovdb/NanoVDB.h) were not found: install "
                        "libnanovdb-dev (.ci/install-deps) or set NANOVDB_INCLUDE_DIR")
  endif()
  add_library(lsvdag_nanovdb INTERFACE)
  target_include_directories(lsvdag_nanovdb SYSTEM INTERFACE ${NANOVDB_INCLUDE_DIR})
  # Its loops run on TBB (which OpenVDB brings) rather than on threads of its own.
  target_compile_definitions(lsvdag_nanovdb INTERFACE NANOVDB_USE_TBB)
  target_link_libraries(lsvdag_nanovdb INTERFACE OpenVDB::openvdb TBB::tbb)
  # lsvdag::io — adapters to third-party formats (meshes via Draco, OpenVDB).
  lsvdag_module(lsvdag_io_module FOLDER io
                USES lsvdag_builder lsvdag_lossy lsvdag_format lsvdag_dag lsvdag_core)
  target_link_libraries(lsvdag_io_module PRIVATE draco::draco OpenVDB::openvdb
                                               $<BUILD_INTERFACE:lsvdag_nanovdb>)
  # Draco's scene headers (the glTF reader) include Eigen, which Draco's
  # package does not carry.
  find_package(Eigen3 REQUIRED NO_MODULE)
  target_link_libraries(lsvdag_io_module PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>)
  # The adapters' parsers of untrusted bytes that need neither Draco nor
  # OpenVDB (the OBJ, PLY and STL scanners, the .vdb pre-parser, the leaf mask
  # conversion): part of lsvdag::io; they see only the core module, and the
  # fuzzers (tests/fuzz) link them on their own.
  lsvdag_module(lsvdag_io_parsers FOLDER io USES lsvdag_core)
  add_library(lsvdag_io)
  add_library(lsvdag::io ALIAS lsvdag_io)
  set_target_properties(lsvdag_io PROPERTIES OUTPUT_NAME lsvdag_io EXPORT_NAME io)
  # OpenVDB's templates keep registries in inline functions' statics: they
  # must stay visible, or each library gets a copy of its own.
  set_target_properties(lsvdag_io_module PROPERTIES VISIBILITY_INLINES_HIDDEN OFF)
  target_sources(lsvdag_io PRIVATE $<TARGET_OBJECTS:lsvdag_io_module>
                                   $<TARGET_OBJECTS:lsvdag_io_parsers>)
  if(BUILD_SHARED_LIBS)
    # Internals are hidden in a shared lsvdag: the adapters carry their own copy of the core.
    target_sources(lsvdag_io PRIVATE $<TARGET_OBJECTS:lsvdag_core>)
  endif()
  target_link_libraries(lsvdag_io PUBLIC lsvdag $<BUILD_INTERFACE:lsvdag_io_module_headers>
                        PRIVATE draco::draco zstd::libzstd_shared)
  # Public: lsvdag/io/vdb_grid.h exposes OpenVDB types.
  target_link_libraries(lsvdag_io PUBLIC OpenVDB::openvdb)
  add_subdirectory(src/io)
endif()

# lsvdag::gpu — the compute shaders of lib/shaders run through Vulkan
# (lsvdag/gpu.h); the shaders are compiled to SPIR-V by glslangValidator.
set(LSVDAG_GPU_BUILT OFF)
if(NOT LSVDAG_BUILD_GPU STREQUAL "OFF")
  find_package(Vulkan QUIET)
  find_program(LSVDAG_GLSLANG glslangValidator)
  if(Vulkan_FOUND AND LSVDAG_GLSLANG)
    set(LSVDAG_GPU_BUILT ON)
  elseif(LSVDAG_BUILD_GPU STREQUAL "ON")
    message(FATAL_ERROR "LSVDAG_BUILD_GPU=ON needs Vulkan's headers and loader (libvulkan-dev) "
                        "and glslangValidator (glslang-tools)")
  else()
    message(STATUS "lsvdag::gpu not built: libvulkan-dev and glslang-tools are needed")
  endif()
endif()
set(LSVDAG_GPU_BUILT ${LSVDAG_GPU_BUILT} PARENT_SCOPE)
if(LSVDAG_GPU_BUILT)
  lsvdag_module(lsvdag_gpu_module FOLDER gpu USES lsvdag_view lsvdag_core)
  add_subdirectory(src/gpu)
  add_library(lsvdag_gpu)
  add_library(lsvdag::gpu ALIAS lsvdag_gpu)
  set_target_properties(lsvdag_gpu PROPERTIES OUTPUT_NAME lsvdag_gpu EXPORT_NAME gpu)
  target_sources(lsvdag_gpu PRIVATE $<TARGET_OBJECTS:lsvdag_gpu_module>)
  target_link_libraries(lsvdag_gpu PUBLIC lsvdag PRIVATE Vulkan::Vulkan)
  install(TARGETS lsvdag_gpu EXPORT lsvdagGpuTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT lsvdagGpuTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
  # The GLSL sources, for engines that compile them with their own pipeline.
  install(DIRECTORY shaders/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lsvdag/shaders)
endif()

# lsvdag::mpi — a Communicator over MPI (lsvdag/mpi.h) for the build across
# processes (docs/distributed.md).
set(LSVDAG_MPI_BUILT OFF)
if(NOT LSVDAG_BUILD_MPI STREQUAL "OFF")
  # The C API, from C++ (not the deprecated C++ bindings).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(LSVDAG_MPI_BUILT ON)
  elseif(LSVDAG_BUILD_MPI STREQUAL "ON")
    message(FATAL_ERROR "LSVDAG_BUILD_MPI=ON needs an MPI implementation (libopenmpi-dev)")
  else()
    message(STATUS "lsvdag::mpi not built: an MPI implementation (libopenmpi-dev) is needed")
  endif()
endif()
set(LSVDAG_MPI_BUILT ${LSVDAG_MPI_BUILT} PARENT_SCOPE)
if(LSVDAG_MPI_BUILT)
  add_library(lsvdag_mpi src/mpi/mpi_communicator.cpp)
  add_library(lsvdag::mpi ALIAS lsvdag_mpi)
  set_target_properties(lsvdag_mpi PROPERTIES OUTPUT_NAME lsvdag_mpi EXPORT_NAME mpi)
  target_link_libraries(lsvdag_mpi PUBLIC lsvdag MPI::MPI_CXX PRIVATE $<BUILD_INTERFACE:lsvdag_warnings>)
  lsvdag_hide_internals(lsvdag_mpi)
  install(TARGETS lsvdag_mpi EXPORT lsvdagMpiTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT lsvdagMpiTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
endif()

# Installation and the config package (find_package(lsvdag)).
include(CMakePackageConfigHelpers)
install(TARGETS lsvdag_reader EXPORT lsvdagReaderTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS lsvdag EXPORT lsvdagTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT lsvdagReaderTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
install(EXPORT lsvdagTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
if(LSVDAG_BUILD_IO)
  install(TARGETS lsvdag_io EXPORT lsvdagIoTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT lsvdagIoTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
endif()
set(_lsvdag_header_excludes)
if(NOT LSVDAG_BUILD_IO)
  list(APPEND _lsvdag_header_excludes PATTERN io EXCLUDE)
endif()
if(NOT LSVDAG_GPU_BUILT)
  list(APPEND _lsvdag_header_excludes PATTERN gpu.h EXCLUDE)
endif()
if(NOT LSVDAG_MPI_BUILT)
  list(APPEND _lsvdag_header_excludes PATTERN mpi.h EXCLUDE)
endif()
install(DIRECTORY include/lsvdag DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${_lsvdag_header_excludes})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lsvdagConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
