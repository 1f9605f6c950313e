find_package(PNG REQUIRED)
add_executable(lsvdag-render main.cpp)
target_link_libraries(lsvdag-render PRIVATE lsvdag::lsvdag lsvdag_app_support PNG::PNG
                                            $<BUILD_INTERFACE:lsvdag_warnings>)
install(TARGETS lsvdag-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
