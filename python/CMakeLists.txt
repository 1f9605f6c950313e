# The Python module `lsvdag` (docs/python.md): a native part, lsvdag._lsvdag,
# built with pybind11, and the package python/lsvdag around it. The build
# tree's python/ folder can be imported (PYTHONPATH=BUILD/python); `cmake
# --install` puts the package where the Python it was built for finds it.
pybind11_add_module(lsvdag_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(lsvdag_python PROPERTIES OUTPUT_NAME _lsvdag
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lsvdag)
target_link_libraries(lsvdag_python PRIVATE lsvdag::io lsvdag_convert_core lsvdag_info_report
                                            $<BUILD_INTERFACE:lsvdag_warnings>)

set(lsvdag_python_files __init__.py __init__.pyi py.typed)
foreach(f IN LISTS lsvdag_python_files)
  configure_file(lsvdag/${f} ${CMAKE_CURRENT_BINARY_DIR}/lsvdag/${f} COPYONLY)
endforeach()

set(LSVDAG_PYTHON_INSTALL_DIR
    "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the lsvdag package, under the install prefix")
install(TARGETS lsvdag_python LIBRARY DESTINATION ${LSVDAG_PYTHON_INSTALL_DIR}/lsvdag)
foreach(f IN LISTS lsvdag_python_files)
  install(FILES lsvdag/${f} DESTINATION ${LSVDAG_PYTHON_INSTALL_DIR}/lsvdag)
endforeach()

if(LSVDAG_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};LSVDAG_CONVERT_EXE=$<TARGET_FILE:lsvdag-convert>;LSVDAG_INFO_EXE=$<TARGET_FILE:lsvdag-info>;LSVDAG_DIFF_EXE=$<TARGET_FILE:lsvdag-diff>;LSVDAG_VALIDATE_EXE=$<TARGET_FILE:lsvdag-validate>;LSVDAG_RENDER_EXE=$<TARGET_FILE:lsvdag-render>;LSVDAG_SAMPLE_MESH=${PROJECT_SOURCE_DIR}/tests/data/sample-knot.drc"
    TIMEOUT 600)
endif()
