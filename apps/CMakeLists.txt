add_subdirectory(common)
add_subdirectory(lsvdag-convert)
add_subdirectory(lsvdag-info)
add_subdirectory(lsvdag-validate)
