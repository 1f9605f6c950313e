# What lsvdag-info prints, shared with the Python module's info().
add_library(lsvdag_info_report STATIC info_report.cpp)
target_include_directories(lsvdag_info_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lsvdag_info_report PUBLIC lsvdag_app_input PRIVATE $<BUILD_INTERFACE:lsvdag_warnings>)

add_executable(lsvdag-info main.cpp)
target_link_libraries(lsvdag-info PRIVATE lsvdag::lsvdag lsvdag_app_input lsvdag_info_report CLI11::CLI11
                                          $<BUILD_INTERFACE:lsvdag_warnings>)
install(TARGETS lsvdag-info RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
