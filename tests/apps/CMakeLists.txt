# The apps run as programs.
#
# lsvdag_app_test(<target> <source> APPS <app>... [LIBS <lib>...] [DEFINES <def>...])
# A test program of `source` that runs the apps named: each is passed as
# LSVDAG_<NAME>_EXE (lsvdag-convert: LSVDAG_CONVERT_EXE), the sample mesh as
# LSVDAG_SAMPLE_MESH, and DEFINES as they are.
function(lsvdag_app_test target source)
  cmake_parse_arguments(T "" "" "APPS;LIBS;DEFINES" ${ARGN})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE lsvdag_test_support ${T_LIBS} GTest::gtest_main
                        $<BUILD_INTERFACE:lsvdag_warnings>)
  set(defines "")
  foreach(app IN LISTS T_APPS)
    string(REPLACE "lsvdag-" "" name ${app})
    string(TOUPPER ${name} name)
    list(APPEND defines "LSVDAG_${name}_EXE=\"$<TARGET_FILE:${app}>\"")
  endforeach()
  list(APPEND defines "LSVDAG_SAMPLE_MESH=\"${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc\"")
  target_compile_definitions(${target} PRIVATE ${defines} ${T_DEFINES})
  add_dependencies(${target} ${T_APPS})
  gtest_discover_tests(${target} TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)
endfunction()

add_executable(lsvdag_convert_cli_tests convert_test.cpp)
target_link_libraries(lsvdag_convert_cli_tests PRIVATE lsvdag_test_support lsvdag::io GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_convert_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc"
                           LSVDAG_GOLDEN_FILE="${PROJECT_SOURCE_DIR}/format-spec/golden/v1.0/sierpinski_l6.lsvdag")
add_dependencies(lsvdag_convert_cli_tests lsvdag-convert)
gtest_discover_tests(lsvdag_convert_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_diff_cli_tests diff_test.cpp)
target_link_libraries(lsvdag_diff_cli_tests PRIVATE lsvdag_test_support GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_diff_cli_tests PRIVATE LSVDAG_DIFF_EXE="$<TARGET_FILE:lsvdag-diff>")
add_dependencies(lsvdag_diff_cli_tests lsvdag-diff)
gtest_discover_tests(lsvdag_diff_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_lossy_cli_tests lossy_cli_test.cpp)
target_link_libraries(lsvdag_lossy_cli_tests PRIVATE lsvdag_test_support lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_lossy_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_INFO_EXE="$<TARGET_FILE:lsvdag-info>"
                           LSVDAG_VALIDATE_EXE="$<TARGET_FILE:lsvdag-validate>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc")
add_dependencies(lsvdag_lossy_cli_tests lsvdag-convert lsvdag-info lsvdag-validate)
gtest_discover_tests(lsvdag_lossy_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

add_executable(lsvdag_interrupt_cli_tests interrupt_test.cpp)
target_link_libraries(lsvdag_interrupt_cli_tests PRIVATE lsvdag_test_support GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_interrupt_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc")
add_dependencies(lsvdag_interrupt_cli_tests lsvdag-convert)
gtest_discover_tests(lsvdag_interrupt_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

lsvdag_app_test(lsvdag_faults_cli_tests faults_test.cpp APPS lsvdag-convert
                DEFINES LSVDAG_IO_FAULTS="$<TARGET_FILE:lsvdag_io_faults>")
add_dependencies(lsvdag_faults_cli_tests lsvdag_io_faults)

# The tools on hostile inputs (tests/data/hostile).
lsvdag_app_test(lsvdag_hostile_cli_tests hostile_test.cpp APPS lsvdag-convert lsvdag-render
                DEFINES LSVDAG_HOSTILE_DIR="${PROJECT_SOURCE_DIR}/tests/data/hostile")

# glTF scenes (.glb) through lsvdag-convert and lsvdag-info.
lsvdag_app_test(lsvdag_gltf_cli_tests gltf_cli_test.cpp APPS lsvdag-convert lsvdag-info)

# One exit-status convention for every tool: a row of the guide's table each.
lsvdag_app_test(lsvdag_exit_codes_cli_tests exit_codes_test.cpp
                APPS lsvdag-convert lsvdag-info lsvdag-validate lsvdag-diff lsvdag-render)

# Every tool in a pseudo terminal: the progress bar advances.
lsvdag_app_test(lsvdag_progress_pty_tests progress_pty_test.cpp LIBS util
                APPS lsvdag-convert lsvdag-info lsvdag-diff lsvdag-render)

find_package(PNG REQUIRED)
add_executable(lsvdag_render_cli_tests render_test.cpp)
target_link_libraries(lsvdag_render_cli_tests PRIVATE lsvdag_test_support PNG::PNG GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_render_cli_tests PRIVATE
                           LSVDAG_RENDER_EXE="$<TARGET_FILE:lsvdag-render>"
                           LSVDAG_RENDER_GOLDEN="${PROJECT_SOURCE_DIR}/tests/data/render-golden-l4-64x48.png")
add_dependencies(lsvdag_render_cli_tests lsvdag-render)
target_link_libraries(lsvdag_render_cli_tests PRIVATE lsvdag::lsvdag)
if(LSVDAG_GPU_BUILT)
  target_compile_definitions(lsvdag_render_cli_tests PRIVATE LSVDAG_RENDER_HAS_GPU=1)
else()
  target_compile_definitions(lsvdag_render_cli_tests PRIVATE LSVDAG_RENDER_HAS_GPU=0)
endif()
gtest_discover_tests(lsvdag_render_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

# Unit tests of the progress-bar text; no app is run.
add_executable(lsvdag_progress_format_tests progress_format_test.cpp)
target_link_libraries(lsvdag_progress_format_tests PRIVATE lsvdag_app_support GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
gtest_discover_tests(lsvdag_progress_format_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

# Every output of lsvdag-convert, byte for byte, against an earlier build's.
add_test(NAME apps.OutputsUnchanged
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outputs_unchanged.sh $<TARGET_FILE:lsvdag-convert>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/outputs-unchanged)

# lsvdag-info, lsvdag-diff and lsvdag-render on meshes, .vdb and .svdag files.
add_executable(lsvdag_scene_inputs_cli_tests scene_inputs_test.cpp)
target_link_libraries(lsvdag_scene_inputs_cli_tests PRIVATE lsvdag_test_support GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_scene_inputs_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_INFO_EXE="$<TARGET_FILE:lsvdag-info>"
                           LSVDAG_DIFF_EXE="$<TARGET_FILE:lsvdag-diff>"
                           LSVDAG_RENDER_EXE="$<TARGET_FILE:lsvdag-render>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc")
add_dependencies(lsvdag_scene_inputs_cli_tests lsvdag-convert lsvdag-info lsvdag-diff lsvdag-render)
gtest_discover_tests(lsvdag_scene_inputs_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

# lsvdag-convert with level tables spilled to disk.
add_executable(lsvdag_spilling_convert_cli_tests spilling_convert_test.cpp)
target_link_libraries(lsvdag_spilling_convert_cli_tests PRIVATE lsvdag_test_support GTest::gtest_main
                      $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_spilling_convert_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc")
add_dependencies(lsvdag_spilling_convert_cli_tests lsvdag-convert)
gtest_discover_tests(lsvdag_spilling_convert_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

# lsvdag-info and lsvdag-validate on the golden files and on damaged ones.
set(LSVDAG_GOLDEN_DIR ${PROJECT_SOURCE_DIR}/format-spec/golden)
if(TARGET lsvdag_format_test_support)
  add_executable(lsvdag_format_app_tests info_validate_test.cpp)
  target_link_libraries(lsvdag_format_app_tests PRIVATE lsvdag_format_test_support lsvdag_test_support
                                                        GTest::gtest_main
                                                        $<BUILD_INTERFACE:lsvdag_warnings>)
  target_compile_definitions(lsvdag_format_app_tests PRIVATE
                             LSVDAG_GOLDEN_DIR="${LSVDAG_GOLDEN_DIR}"
                             LSVDAG_INFO_EXE="$<TARGET_FILE:lsvdag-info>"
                             LSVDAG_VALIDATE_EXE="$<TARGET_FILE:lsvdag-validate>")
  add_dependencies(lsvdag_format_app_tests lsvdag-info lsvdag-validate)
  gtest_discover_tests(lsvdag_format_app_tests DISCOVERY_TIMEOUT 60)
endif()

# The node encodings through lsvdag-convert, -info, -validate, -diff and -render.
add_executable(lsvdag_encoding_cli_tests encoding_cli_test.cpp)
target_link_libraries(lsvdag_encoding_cli_tests PRIVATE lsvdag_test_support lsvdag::lsvdag
                      GTest::gtest_main $<BUILD_INTERFACE:lsvdag_warnings>)
target_compile_definitions(lsvdag_encoding_cli_tests PRIVATE
                           LSVDAG_CONVERT_EXE="$<TARGET_FILE:lsvdag-convert>"
                           LSVDAG_INFO_EXE="$<TARGET_FILE:lsvdag-info>"
                           LSVDAG_VALIDATE_EXE="$<TARGET_FILE:lsvdag-validate>"
                           LSVDAG_DIFF_EXE="$<TARGET_FILE:lsvdag-diff>"
                           LSVDAG_RENDER_EXE="$<TARGET_FILE:lsvdag-render>"
                           LSVDAG_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc")
add_dependencies(lsvdag_encoding_cli_tests lsvdag-convert lsvdag-info lsvdag-validate lsvdag-diff
                 lsvdag-render)
gtest_discover_tests(lsvdag_encoding_cli_tests TEST_PREFIX "apps." DISCOVERY_TIMEOUT 60)

# .nvdb output read back with NanoVDB, against lsvdag-info and the .vdb output,
# and checked by NanoVDB's tools when they are installed.
lsvdag_app_test(lsvdag_nanovdb_cli_tests nanovdb_cli_test.cpp APPS lsvdag-convert lsvdag-info
                LIBS lsvdag::io lsvdag_nanovdb)

# lsvdag-convert under mpirun, on 1 to 3 ranks of this machine. Not under
# the sanitizers, which would report Open MPI's own allocations; the merge
# across ranks is tested there on thread ranks (tests/builder/distributed_test.cpp).
if(LSVDAG_MPI_BUILT AND MPIEXEC_EXECUTABLE AND NOT LSVDAG_SANITIZE)
  lsvdag_app_test(lsvdag_mpi_cli_tests mpi_test.cpp APPS lsvdag-convert
                  DEFINES "LSVDAG_MPIEXEC=\"${MPIEXEC_EXECUTABLE}\"")
endif()
