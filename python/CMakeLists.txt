# The `derrick` Python module (issue 20, docs/python.md): the subcommands' jobs as functions on
# dicts, with NumPy arrays in and out, identified models, and lib's plants and controllers.
# It links the same libraries as the command-line program (derrick_app: the jobs), so a job run
# from Python is the CLI's job. Few translation units: pybind11 and Eigen are heavy to compile.

# The static libraries are linked into a shared object, so their code must be position-independent.
set_property(TARGET derrick_core derrick_solvers derrick_identification derrick_estimators derrick_app
                    derrick_app_support PROPERTY POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(derrick_python MODULE
  module.cc
  convert.cc
  run_control.cc
  jobs.cc
  model.cc
  plants.cc)
# The import name is `derrick`; the target name keeps clear of the CLI's.
set_target_properties(derrick_python PROPERTIES
  OUTPUT_NAME derrick
  # build/<preset>/python/derrick.cpython-*.so: PYTHONPATH=build/release/python imports it.
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(derrick_python PRIVATE derrick_app)
# apps/generated/demo_job.h: the embedded identify job, which identify() without a job runs as the CLI does.
target_include_directories(derrick_python PRIVATE ${PROJECT_BINARY_DIR}/apps/generated)
target_compile_options(derrick_python PRIVATE -Wall -Wextra)
target_compile_definitions(derrick_python PRIVATE DERRICK_VERSION="${PROJECT_VERSION}")
# job_table.h's JobFile is all the module needs of toml++: dicts become TOML text (convert.cc).

# Installed where the prefix's Python looks for modules: lib/python3.X/dist-packages (not
# CMAKE_INSTALL_LIBDIR, which is lib/x86_64-linux-gnu for prefix /usr, where Python does not look).
# Debian's python3 searches /usr/local/lib/python3.X/dist-packages, the default prefix's; any other
# prefix needs PYTHONPATH=<prefix>/lib/python3.X/dist-packages.
set(DERRICK_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the derrick Python module, relative to the prefix")
install(TARGETS derrick_python LIBRARY DESTINATION ${DERRICK_PYTHON_INSTALL_DIR})

# The pytest suite (tests/python), as one ctest test labelled `python`: ./derrick test runs it.
if(DERRICK_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE _derrick_pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(_derrick_pytest_missing)
    message(WARNING "derrick: pytest or numpy cannot be imported by ${Python3_EXECUTABLE} "
                    "(python3-pytest, python3-numpy): the Python tests are not registered")
  else()
    add_test(NAME python_bindings
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_bindings PROPERTIES
      LABELS python
      TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};DERRICK_CLI=$<TARGET_FILE:derrick_cli>;PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
