add_library(lsvdag_app_support STATIC app_support.cpp)
target_include_directories(lsvdag_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lsvdag_app_support PUBLIC lsvdag::lsvdag CLI11::CLI11 PRIVATE lsvdag_warnings)
target_compile_definitions(lsvdag_app_support PUBLIC LSVDAG_VERSION_STRING="${PROJECT_VERSION}")
