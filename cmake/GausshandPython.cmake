# Finds what the Python bindings (src/python/, docs/python.md) need and decides whether they
# are built: GAUSSHAND_PYTHON (ON/OFF) from the cache option GAUSSHAND_BUILD_PYTHON, AUTO by
# default: ON when pybind11, a Python 3 interpreter with its development files and NumPy are
# all found, else OFF with a line saying what is missing (AUTO is decided at every
# configure, so installing the packages later turns the bindings on). ON without them is an
# error.
#
# The interpreter is Python3_EXECUTABLE: by default Debian's /usr/bin/python3, whose
# python3-numpy and python3-pytest tools/setup.sh installs (a pyenv or venv python3 earlier on
# PATH usually lacks them); -DPython3_EXECUTABLE=/path/to/python3 picks another one.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the bindings and their tests")
endif()

set(gausshand_python_missing "")
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  set(gausshand_python_missing "Python 3 with its development files (Debian: python3-dev)")
else()
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    set(gausshand_python_missing "pybind11 (Debian: pybind11-dev)")
  else()
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy; print(numpy.__version__)"
                    RESULT_VARIABLE numpy_result OUTPUT_VARIABLE GAUSSHAND_NUMPY_VERSION
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(NOT numpy_result EQUAL 0)
      set(gausshand_python_missing "NumPy for ${Python3_EXECUTABLE} (Debian: python3-numpy)")
    endif()
  endif()
endif()

set(GAUSSHAND_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python bindings (docs/python.md): AUTO (ON when pybind11 and NumPy are found), ON or OFF")
set_property(CACHE GAUSSHAND_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
if(GAUSSHAND_BUILD_PYTHON STREQUAL "AUTO")
  if(gausshand_python_missing STREQUAL "")
    set(GAUSSHAND_PYTHON ON)
  else()
    set(GAUSSHAND_PYTHON OFF)
  endif()
elseif(GAUSSHAND_BUILD_PYTHON)
  set(GAUSSHAND_PYTHON ON)
else()
  set(GAUSSHAND_PYTHON OFF)
endif()

if(GAUSSHAND_PYTHON AND NOT gausshand_python_missing STREQUAL "")
  message(FATAL_ERROR "GAUSSHAND_BUILD_PYTHON is ON but ${gausshand_python_missing} was not found; "
                      "install it (tools/setup.sh) or set -DPython3_EXECUTABLE=... to a python3 that has it")
elseif(GAUSSHAND_PYTHON)
  message(STATUS "gausshand: Python bindings ON: ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
                 "NumPy ${GAUSSHAND_NUMPY_VERSION}, pybind11 ${pybind11_VERSION})")
else()
  if(gausshand_python_missing STREQUAL "")
    message(STATUS "gausshand: Python bindings OFF (GAUSSHAND_BUILD_PYTHON=OFF)")
  else()
    message(STATUS "gausshand: Python bindings OFF: ${gausshand_python_missing} not found")
  endif()
endif()
