find_package(PNG REQUIRED)
add_executable(lsvdag-render main.cpp camera.cpp caster.cpp png_writer.cpp)
target_link_libraries(lsvdag-render PRIVATE lsvdag::lsvdag lsvdag_app_input PNG::PNG
                                            $<BUILD_INTERFACE:lsvdag_warnings>)
# The library's atomic file replacement (lib/src/core/file_io.h), as the tests use it.
target_include_directories(lsvdag-render PRIVATE ${PROJECT_SOURCE_DIR}/lib/src)
install(TARGETS lsvdag-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LSVDAG_GPU_BUILT)
  target_link_libraries(lsvdag-render PRIVATE lsvdag::gpu)
  target_compile_definitions(lsvdag-render PRIVATE LSVDAG_RENDER_GPU=1)
else()
  target_compile_definitions(lsvdag-render PRIVATE LSVDAG_RENDER_GPU=0)
endif()
