# The Python module `uafusion`: a pure-Python package (uafusion/) around the compiled
# uafusion._uafusion, laid out in build/python so that PYTHONPATH=build/python finds it.
# Built for the system Python (/usr/bin/python3, whose numpy and pybind11 Debian ships) unless
# Python3_EXECUTABLE says otherwise.
set(pkg ${PROJECT_BINARY_DIR}/python/uafusion)
set(sources module.cc numpy_input.cc numpy_output.cc conventions_bindings.cc geometry_bindings.cc)
if(UAFUSION_WITH_TORCH)
  list(APPEND sources network_bindings.cc)
endif()
# NO_EXTRAS: no LTO (the module is a thin layer over static libraries built without it).
pybind11_add_module(uafusion_python MODULE NO_EXTRAS ${sources})
set_target_properties(uafusion_python PROPERTIES OUTPUT_NAME _uafusion
                      LIBRARY_OUTPUT_DIRECTORY ${pkg})
target_compile_options(uafusion_python PRIVATE ${UAFUSION_WARNINGS})
target_link_libraries(uafusion_python PRIVATE uafusion::core fmt::fmt)
if(UAFUSION_WITH_TORCH)
  target_link_libraries(uafusion_python PRIVATE uafusion::torch)
endif()

# Where the build tree's package finds the shipped model and sigma correction: the source tree's
# models/.
set(UAFUSION_MODEL_DIRS "'${PROJECT_SOURCE_DIR}/models'")
configure_file(_paths.py.in ${pkg}/_paths.py @ONLY)
configure_file(uafusion/__init__.py ${pkg}/__init__.py COPYONLY)

# Installed where Debian's python3 looks (PREFIX/lib/python3/dist-packages), with a _paths.py
# that finds PREFIX/share/uafusion/models relative to itself (so DESTDIR and --prefix work).
set(UAFUSION_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where cmake --install puts the Python package, relative to the prefix")
install(TARGETS uafusion_python LIBRARY DESTINATION ${UAFUSION_PYTHON_INSTALL_DIR}/uafusion)
install(FILES uafusion/__init__.py DESTINATION ${UAFUSION_PYTHON_INSTALL_DIR}/uafusion)
file(WRITE ${PROJECT_BINARY_DIR}/python_install/_paths.py
     "# Written by CMake for the installed package: PREFIX/share/uafusion/models.\n"
     "import os\n"
     "MODEL_DIRS = [os.path.normpath(os.path.join(os.path.dirname(__file__), '..', '..', '..', "
     "'..', 'share', 'uafusion', 'models'))]\n")
install(FILES ${PROJECT_BINARY_DIR}/python_install/_paths.py
        DESTINATION ${UAFUSION_PYTHON_INSTALL_DIR}/uafusion)
