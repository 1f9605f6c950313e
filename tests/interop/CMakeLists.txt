# Exports read by real third-party clients (OpenVDB's vdb_print, pyopenvdb).
add_test(NAME interop.vdb_clients
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vdb_clients.sh $<TARGET_FILE:lsvdag-convert>
                 $<TARGET_FILE:lsvdag-info> ${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc
                 ${CMAKE_CURRENT_BINARY_DIR}/work)
