add_executable(lsvdag-validate main.cpp)
target_link_libraries(lsvdag-validate PRIVATE lsvdag::lsvdag lsvdag_app_support CLI11::CLI11
                                              $<BUILD_INTERFACE:lsvdag_warnings>)
install(TARGETS lsvdag-validate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
