# The Python module: python/cubist/ (the package) around _cubist (pybind11), built into
# <build>/python/cubist and installed into the prefix's site-packages.
# Debian's interpreter, where python3-numpy and python3-pytest are, unless told otherwise (a
# pyenv or venv python3 first on PATH often has neither).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)  # Debian: pybind11-dev

pybind11_add_module(cubist_python MODULE module.cpp options.cpp arrays.cpp)
target_link_libraries(cubist_python PRIVATE cubist::cubist cubist_build_flags cubist_warnings)
set(package_dir ${PROJECT_BINARY_DIR}/python/cubist)
set_target_properties(cubist_python PROPERTIES OUTPUT_NAME _cubist LIBRARY_OUTPUT_DIRECTORY ${package_dir})
set(package_files __init__.py __init__.pyi py.typed batch.py style_file.py)
foreach(file ${package_files})
  configure_file(cubist/${file} ${package_dir}/${file} COPYONLY)
endforeach()

set(CUBIST_PYTHON_INSTALL_DIR
    lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages
    CACHE STRING "Where under the prefix the cubist Python package is installed")
get_target_property(core_type cubist_core TYPE)
if(core_type STREQUAL "SHARED_LIBRARY")
  # A shared libcubist is found from the module in the build tree and under the prefix, with one
  # RUNPATH for both, as the command's (cmake/install.cmake says why: else CMake ends it with an
  # empty entry, the working directory).
  include(GNUInstallDirs)
  get_target_property(core_dir cubist_core BINARY_DIR)
  file(RELATIVE_PATH to_build_tree ${package_dir} ${core_dir})
  file(RELATIVE_PATH to_prefix_lib /prefix/${CUBIST_PYTHON_INSTALL_DIR}/cubist /prefix/${CMAKE_INSTALL_LIBDIR})
  set_target_properties(cubist_python PROPERTIES BUILD_WITH_INSTALL_RPATH ON
                        INSTALL_RPATH "$ORIGIN/${to_prefix_lib};$ORIGIN/${to_build_tree}")
endif()
if(CUBIST_INSTALL)
  install(TARGETS cubist_python LIBRARY DESTINATION ${CUBIST_PYTHON_INSTALL_DIR}/cubist)
  list(TRANSFORM package_files PREPEND cubist/)
  install(FILES ${package_files} DESTINATION ${CUBIST_PYTHON_INSTALL_DIR}/cubist)
endif()
set(CUBIST_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)  # for the tests
