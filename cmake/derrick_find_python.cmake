# Decides DERRICK_BUILD_PYTHON (top-level CMakeLists.txt): ON when the Python 3 interpreter with its
# development headers and pybind11 are found, OFF with a message saying what is missing.
#
# Debian's python3-pybind11 and python3-numpy are installed for the system interpreter
# (/usr/bin/python3); an interpreter earlier on PATH (pyenv, a venv) does not see them, and a module
# built for it could not import numpy. So the system one is preferred unless Python3_EXECUTABLE is
# given (-DPython3_EXECUTABLE=... for another interpreter with its own pybind11 and numpy).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the derrick module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
set(_derrick_python_missing "")
if(NOT Python3_Development.Module_FOUND)
  set(_derrick_python_missing "the Python 3 headers (python3-dev)")
else()
  # pybind11's CMake files live in its Python package on Debian; ask the interpreter where.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                  OUTPUT_VARIABLE _derrick_pybind11_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  find_package(pybind11 2.6 CONFIG QUIET HINTS ${_derrick_pybind11_dir})
  if(NOT pybind11_FOUND)
    set(_derrick_python_missing "pybind11 (python3-pybind11)")
  endif()
endif()
if(_derrick_python_missing STREQUAL "")
  if(NOT DEFINED DERRICK_BUILD_PYTHON)
    set(DERRICK_BUILD_PYTHON ON CACHE BOOL "Build the derrick Python module (pybind11)")
  endif()
  message(STATUS "derrick: Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
else()
  if(DERRICK_BUILD_PYTHON)
    message(FATAL_ERROR "derrick: DERRICK_BUILD_PYTHON is ON but ${_derrick_python_missing} was not found")
  endif()
  set(DERRICK_BUILD_PYTHON OFF CACHE BOOL "Build the derrick Python module (pybind11)")
  message(STATUS "derrick: Python module not built: ${_derrick_python_missing} not found")
endif()
