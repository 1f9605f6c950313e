# lsvdag::lsvdag — the core library: no OpenVDB, no Draco.
add_library(lsvdag)
add_library(lsvdag::lsvdag ALIAS lsvdag)
set_target_properties(lsvdag PROPERTIES OUTPUT_NAME lsvdag EXPORT_NAME lsvdag)
target_include_directories(lsvdag PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(lsvdag PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(lsvdag PUBLIC cxx_std_17)
target_link_libraries(lsvdag PRIVATE $<BUILD_INTERFACE:lsvdag_warnings> zstd::libzstd_shared
                      PUBLIC Threads::Threads)
target_compile_definitions(lsvdag PRIVATE LSVDAG_VERSION_STRING="${PROJECT_VERSION}")

# Each module lists its own sources.
add_subdirectory(src/core)
add_subdirectory(src/dag)
add_subdirectory(src/build)
add_subdirectory(src/format)
add_subdirectory(src/lossy)
add_subdirectory(src/view)

if(LSVDAG_BUILD_IO)
  find_package(draco REQUIRED)
  # OpenVDB's CMake find modules ship with libopenvdb-dev; TBB comes from its own config package.
  list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB)
  find_package(TBB CONFIG REQUIRED)
  # FindOpenVDB sets BUILD_SHARED_LIBS ON in the caller's scope; keep ours.
  set(_lsvdag_had_shared_libs_setting "${BUILD_SHARED_LIBS}")
  find_package(OpenVDB REQUIRED)
  set(BUILD_SHARED_LIBS "${_lsvdag_had_shared_libs_setting}")
  # lsvdag::io — adapters to third-party formats (meshes via Draco, OpenVDB).
  add_library(lsvdag_io)
  add_library(lsvdag::io ALIAS lsvdag_io)
  set_target_properties(lsvdag_io PROPERTIES OUTPUT_NAME lsvdag_io EXPORT_NAME io)
  target_include_directories(lsvdag_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(lsvdag_io PUBLIC lsvdag PRIVATE $<BUILD_INTERFACE:lsvdag_warnings> draco::draco)
  # Public: lsvdag/io/vdb_grid.h exposes OpenVDB types.
  target_link_libraries(lsvdag_io PUBLIC OpenVDB::openvdb)
  add_subdirectory(src/io)
endif()

# Installation and the config package (find_package(lsvdag)).
include(CMakePackageConfigHelpers)
set(lsvdag_targets lsvdag)
if(LSVDAG_BUILD_IO)
  list(APPEND lsvdag_targets lsvdag_io)
endif()
install(TARGETS ${lsvdag_targets} EXPORT lsvdagTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/lsvdag DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lsvdagTargets NAMESPACE lsvdag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/lsvdagConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/lsvdagConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lsvdag)
