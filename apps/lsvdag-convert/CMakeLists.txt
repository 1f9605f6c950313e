# The conversion (command line, pipeline, report), shared with the Python
# module's convert(), which runs the same options through the same code.
add_library(lsvdag_convert_core STATIC cli.cpp pipeline.cpp report.cpp)
target_include_directories(lsvdag_convert_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lsvdag_convert_core PUBLIC lsvdag::io lsvdag_app_input PRIVATE lsvdag_warnings)

add_executable(lsvdag-convert main.cpp ranks.cpp)
target_link_libraries(lsvdag-convert PRIVATE lsvdag_convert_core lsvdag_warnings)
# Under mpirun or srun the build runs across the job's ranks (ranks.h).
if(LSVDAG_MPI_BUILT)
  target_link_libraries(lsvdag-convert PRIVATE lsvdag::mpi)
  target_compile_definitions(lsvdag-convert PRIVATE LSVDAG_CONVERT_MPI=1)
else()
  target_compile_definitions(lsvdag-convert PRIVATE LSVDAG_CONVERT_MPI=0)
endif()
install(TARGETS lsvdag-convert RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
