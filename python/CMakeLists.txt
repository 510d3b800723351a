# The Python module `phri` (pybind11): a thin layer over phri::core, phri::identification and
# phri::tuning. Built when pybind11, Python 3 (interpreter and headers) and NumPy are found;
# docs/python.md says how to use it from the build tree and where `cmake --install` puts it.
#
# Layout, the same in the build tree and the install tree:
#   <dir>/phri/__init__.py      the Python side (argument conversion only)
#   <dir>/phri/_phri.<abi>.so   the extension
# with <dir> = <build>/python, or <prefix>/PHRI_PYTHON_INSTALL_DIR once installed.

# A sanitized extension cannot be loaded by an uninstrumented python3 (the ASan runtime must come
# first in the process), so the instrumented builds leave the module out.
if(PHRI_SANITIZE OR PHRI_BUILD_FUZZERS)
  message(STATUS "phri: Python module not built: the sanitizer/fuzzer build instruments every "
                 "object, and an instrumented extension does not load into Debian's python3")
  return()
endif()

# Debian's interpreter by default (a pyenv or conda python3 earlier on PATH lacks Debian's
# numpy and pytest and installs elsewhere); -DPython3_EXECUTABLE=... selects another one.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 the phri module is built for")
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "phri: Python module not built: needs pybind11 (Debian: pybind11-dev) and "
                 "Python 3 with its headers (python3-dev); PHRI_WITH_PYTHON=OFF silences this")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                RESULT_VARIABLE PHRI_NUMPY_MISSING OUTPUT_QUIET ERROR_QUIET)
if(PHRI_NUMPY_MISSING)
  message(STATUS "phri: Python module not built: ${Python3_EXECUTABLE} has no numpy "
                 "(Debian: python3-numpy)")
  return()
endif()

# Where `cmake --install` puts the package, relative to the prefix: the tail of the
# interpreter's default platform site directory (sysconfig; Debian's python3:
# /usr/local/lib/python3.11/dist-packages, so lib/python3.11/dist-packages under the default
# prefix /usr/local, which Debian's python3 searches; Python3_SITEARCH is Debian's
# /usr/lib/python3/dist-packages, for Debian's own packages).
execute_process(COMMAND ${Python3_EXECUTABLE} -c
                        "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE PHRI_PYTHON_PLATLIB OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT PHRI_PYTHON_PLATLIB)
  set(PHRI_PYTHON_PLATLIB "${Python3_SITEARCH}")
endif()
string(REGEX MATCH "lib(64)?/python[^/]*/(site|dist)-packages$" PHRI_PYTHON_SITE_TAIL
       "${PHRI_PYTHON_PLATLIB}")
if(NOT PHRI_PYTHON_SITE_TAIL)
  set(PHRI_PYTHON_SITE_TAIL "${PHRI_PYTHON_PLATLIB}")
endif()
set(PHRI_PYTHON_INSTALL_DIR "${PHRI_PYTHON_SITE_TAIL}" CACHE STRING
    "Install directory of the Python package phri (relative: under CMAKE_INSTALL_PREFIX)")

# NO_EXTRAS: no link-time optimisation (minutes of serial LTO on a small machine for no
# measurable gain: the work is in the static libraries, which are not LTO-compiled).
pybind11_add_module(phri_python MODULE NO_EXTRAS
  module.cc config_bindings.cc sim_bindings.cc identification_bindings.cc tuning_bindings.cc
  controller_bindings.cc)
target_link_libraries(phri_python PRIVATE phri_core phri_identification phri_tuning)
target_compile_options(phri_python PRIVATE ${PHRI_WARNINGS})
set(PHRI_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(phri_python PROPERTIES OUTPUT_NAME _phri
                      LIBRARY_OUTPUT_DIRECTORY ${PHRI_PYTHON_DIR}/phri)
configure_file(phri/__init__.py ${PHRI_PYTHON_DIR}/phri/__init__.py COPYONLY)

# The installed package finds share/phri (scenarios, operators) through its prefix:
# _install.py holds the path from the package folder to the prefix.
if(IS_ABSOLUTE "${PHRI_PYTHON_INSTALL_DIR}")
  set(PHRI_PYTHON_PACKAGE_DIR "${PHRI_PYTHON_INSTALL_DIR}/phri")
  file(RELATIVE_PATH PHRI_PYTHON_TO_PREFIX "${PHRI_PYTHON_PACKAGE_DIR}" "${CMAKE_INSTALL_PREFIX}")
else()
  file(RELATIVE_PATH PHRI_PYTHON_TO_PREFIX "/prefix/${PHRI_PYTHON_INSTALL_DIR}/phri" "/prefix")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/_install.py
     "# Written by CMake: the install prefix, relative to this folder.\n"
     "PREFIX_FROM_PACKAGE = \"${PHRI_PYTHON_TO_PREFIX}\"\n")
install(TARGETS phri_python LIBRARY DESTINATION ${PHRI_PYTHON_INSTALL_DIR}/phri)
install(FILES phri/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/_install.py
        DESTINATION ${PHRI_PYTHON_INSTALL_DIR}/phri)
message(STATUS "phri: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}); build tree: "
               "PYTHONPATH=${PHRI_PYTHON_DIR}; installs to "
               "<prefix>/${PHRI_PYTHON_INSTALL_DIR}/phri")

# Tests: pytest over tests/python with the build tree's package first on the path, and the
# installed package imported from a temporary prefix.
if(PHRI_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                  RESULT_VARIABLE PHRI_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(PHRI_PYTEST_MISSING)
    message(STATUS "phri: Python tests not added: ${Python3_EXECUTABLE} has no pytest "
                   "(Debian: python3-pytest)")
  else()
    add_test(NAME PythonModule
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${PHRI_SOURCE_DIR}/tests/python)
    # The data-folder rule of the C++ tests (tests/CMakeLists.txt): required where it exists.
    if(PHRI_TESTS_REQUIRE_DATA)
      set(_phri_python_require_data PHRI_REQUIRE_DATA=1)
    else()
      set(_phri_python_require_data PHRI_REQUIRE_DATA=0)
    endif()
    set_tests_properties(PythonModule PROPERTIES TIMEOUT 300
                         ENVIRONMENT "PYTHONPATH=${PHRI_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;${_phri_python_require_data}")
    add_test(NAME PythonInstall
             COMMAND ${PHRI_SOURCE_DIR}/tests/python/install_test.sh ${CMAKE_BINARY_DIR}
                     ${Python3_EXECUTABLE} ${PHRI_PYTHON_INSTALL_DIR})
    set_tests_properties(PythonInstall PROPERTIES TIMEOUT 300)
  endif()
endif()
