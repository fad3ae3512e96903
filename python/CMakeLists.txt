# The Python package `eostab` (docs/python.md): the compiled extension _eostab
# (pybind11) over the same library the command line uses, plus the pure-Python
# parts (eostab/__init__.py, eostab/dask.py), the stub _eostab.pyi and py.typed.
#
# The package is assembled in ${CMAKE_BINARY_DIR}/python/eostab, so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import eostab"
# works from the build folder, and `cmake --install` copies the same folder to
# EOSTAB_PYTHON_INSTALL_DIR (relative to the install prefix).

# The interpreter: Debian's /usr/bin/python3 unless Python_EXECUTABLE is given
# (on this project's machines the python3 on PATH is another interpreter,
# without Debian's numpy, pandas and dask).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the eostab module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
message(STATUS "eostab: Python module for ${Python_EXECUTABLE} (${Python_VERSION})")

# Where `cmake --install` puts the package, relative to CMAKE_INSTALL_PREFIX:
# Debian's interpreters look in PREFIX/lib/python3.X/dist-packages (for the
# prefixes /usr/local and /usr alike), other interpreters in their
# site-packages under the prefix scheme.
if(NOT EOSTAB_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
            "import os, sys, sysconfig
scheme = sysconfig.get_default_scheme() if hasattr(sysconfig, 'get_default_scheme') else 'posix_prefix'
if scheme == 'posix_local':
    print('lib/python%d.%d/dist-packages' % sys.version_info[:2])
else:
    print(os.path.relpath(sysconfig.get_path('platlib', 'posix_prefix', {'base': '/P', 'platbase': '/P'}), '/P'))"
    OUTPUT_VARIABLE _eostab_pydir
    OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
  set(EOSTAB_PYTHON_INSTALL_DIR "${_eostab_pydir}" CACHE STRING
      "Install folder of the eostab Python package, relative to CMAKE_INSTALL_PREFIX")
endif()

# The extension links the static library, whose objects must then be
# position-independent (the executables are PIE on Debian anyway).
set_target_properties(${EOSTAB_LIBRARIES} PROPERTIES POSITION_INDEPENDENT_CODE ON)
# A static library's functions are never interposed: let GCC inline and clone
# them as in non-PIC code (the Release stage builds the module too, and its
# benchmarks measure this library).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  foreach(lib ${EOSTAB_LIBRARIES})
    target_compile_options(${lib} PRIVATE -fno-semantic-interposition)
  endforeach()
endif()

# No link-time optimization of the module (pybind11's default in Release): the
# engine is the static library, compiled as usual; LTO of the bindings alone
# gains nothing and makes GCC 12 print false -Wstringop-overflow warnings.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)

set(EOSTAB_PY_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/eostab)
file(GLOB EOSTAB_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_eostab MODULE ${EOSTAB_PY_SOURCES})
if(EOSTAB_UNITY_BUILD)
  set_target_properties(_eostab PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EOSTAB_UNITY_BATCH_SIZE})
endif()
target_include_directories(_eostab PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(_eostab PRIVATE ${EOSTAB_WARNINGS})
# eostab.paper()'s default scenario folder is found from the module's own file,
# as the program finds it (include/eostab/io/data_dir.hpp): in the build tree a
# locator next to the module names this source tree (never installed); an
# installed module goes from its folder to the installed data folder.
cmake_path(ABSOLUTE_PATH EOSTAB_PYTHON_INSTALL_DIR BASE_DIRECTORY "/eostab-prefix" OUTPUT_VARIABLE _eostab_pymod)
cmake_path(APPEND _eostab_pymod "eostab")
cmake_path(ABSOLUTE_PATH EOSTAB_INSTALL_DATADIR BASE_DIRECTORY "/eostab-prefix" OUTPUT_VARIABLE _eostab_pydata)
cmake_path(RELATIVE_PATH _eostab_pydata BASE_DIRECTORY "${_eostab_pymod}" OUTPUT_VARIABLE EOSTAB_PY_TO_DATA_DIR)
target_compile_definitions(_eostab PRIVATE EOSTAB_PY_TO_DATA_DIR="${EOSTAB_PY_TO_DATA_DIR}")
file(GENERATE OUTPUT "${EOSTAB_PY_PACKAGE_DIR}/eostab-data-dir.txt" CONTENT "${PROJECT_SOURCE_DIR}\n")
target_link_libraries(_eostab PRIVATE eostab)
set_target_properties(_eostab PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${EOSTAB_PY_PACKAGE_DIR})

# The pure-Python files, copied next to the extension (configure_file reruns
# CMake when one of them changes, so the build folder never holds a stale copy).
foreach(f __init__.py _pythonic.py _results.py dask.py plot.py _eostab.pyi py.typed)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/eostab/${f} ${EOSTAB_PY_PACKAGE_DIR}/${f} COPYONLY)
endforeach()

install(TARGETS _eostab LIBRARY DESTINATION ${EOSTAB_PYTHON_INSTALL_DIR}/eostab COMPONENT python)
install(FILES eostab/__init__.py eostab/_pythonic.py eostab/_results.py eostab/dask.py eostab/plot.py eostab/_eostab.pyi eostab/py.typed
        DESTINATION ${EOSTAB_PYTHON_INSTALL_DIR}/eostab COMPONENT python)
