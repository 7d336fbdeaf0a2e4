# The Python module: the package build/python/tribodem, its compiled part _tribodem beside
# the pure-Python files. PYTHONPATH=build/python python3 -c 'import tribodem'
set(TRIBODEM_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/tribodem)
# NO_EXTRAS: no link-time optimisation (the core it links is built without) and no stripping
pybind11_add_module(_tribodem NO_EXTRAS module.cpp errors.cpp scenario.cpp run.cpp state.cpp)
target_link_libraries(_tribodem PRIVATE tribodem_core tribodem_warnings)
set_target_properties(_tribodem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TRIBODEM_PACKAGE_DIR})
foreach(file __init__.py outputs.py)
  configure_file(tribodem/${file} ${TRIBODEM_PACKAGE_DIR}/${file} COPYONLY)
endforeach()
