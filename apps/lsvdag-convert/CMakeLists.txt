# The conversion (command line, pipeline, report), shared with the Python
# module's convert(), which runs the same options through the same code.
add_library(lsvdag_convert_core STATIC cli.cpp pipeline.cpp report.cpp)
target_include_directories(lsvdag_convert_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lsvdag_convert_core PUBLIC lsvdag::io lsvdag_app_input PRIVATE lsvdag_warnings)

add_executable(lsvdag-convert main.cpp)
target_link_libraries(lsvdag-convert PRIVATE lsvdag_convert_core lsvdag_warnings)
install(TARGETS lsvdag-convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
