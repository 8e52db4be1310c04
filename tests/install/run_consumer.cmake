# Run with cmake -P (see tests.cmake). Inputs:
#   PYTHON  the interpreter the Python module is built for (when it is)
#   SRC   tests/install (holds consumer/)        BIN   the derrick build tree to install
#   WORK  scratch directory (wiped first)        SOURCE_DIR   the derrick source tree
#   GENERATOR, MAKE_PROGRAM, CXX_COMPILER, CXX_COMPILER_LAUNCHER, BUILD_TYPE, CXX_FLAGS,
#   EXE_LINKER_FLAGS: how the derrick tree was built   EXPECTED_VERSION: PROJECT_VERSION
#   BINDIR, LIBDIR, INCLUDEDIR, DATADIR: the tree's CMAKE_INSTALL_* directories, relative to the prefix
# Every step must succeed; the first failure stops the test with its output.
cmake_minimum_required(VERSION 3.20)

foreach(var SRC BIN WORK SOURCE_DIR GENERATOR CXX_COMPILER EXPECTED_VERSION BINDIR LIBDIR INCLUDEDIR DATADIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

set(prefix "${WORK}/prefix")
set(consumer_bin "${WORK}/consumer-build")
# A fresh start each run, so that a header removed from the tree cannot survive in the prefix.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(step name)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmdline "${ARGN}")
    message(FATAL_ERROR "install test: ${name} failed (${rc})\n  ${cmdline}\n${out}")
  endif()
  message(STATUS "install test: ${name} ok")
endfunction()

# Every file of `from` (relative paths matching `pattern`) must be under `to`.
function(expect_copies what from to pattern)
  file(GLOB_RECURSE files RELATIVE "${from}" "${from}/${pattern}")
  if(NOT files)
    message(FATAL_ERROR "install test: no ${what} found in ${from}")
  endif()
  foreach(f ${files})
    if(NOT EXISTS "${to}/${f}")
      message(FATAL_ERROR "install test: ${what} ${f} is not installed in ${to}")
    endif()
  endforeach()
  list(LENGTH files n)
  message(STATUS "install test: ${n} ${what} installed")
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install "${BIN}" --prefix "${prefix}")
# The program installs as `derrick` (not the build tree's derrick_cli), and runs from the prefix.
if(EXISTS "${BIN}/apps/derrick_cli")
  if(EXISTS "${prefix}/${BINDIR}/derrick_cli" OR NOT EXISTS "${prefix}/${BINDIR}/derrick")
    message(FATAL_ERROR "install test: the program must install as ${BINDIR}/derrick")
  endif()
  step("run the installed program" "${prefix}/${BINDIR}/derrick" --help)
endif()
# The Python module (python/, when the tree builds it) installs where the prefix's Python looks,
# lib/python3.X/dist-packages, and imports from there, away from the build tree.
file(GLOB built_module "${BIN}/python/derrick*.so")
if(built_module)
  file(GLOB installed_module "${prefix}/lib/python3*/dist-packages/derrick*.so")
  if(NOT installed_module)
    message(FATAL_ERROR "install test: the Python module is not installed under ${prefix}/lib/python3*/dist-packages")
  endif()
  get_filename_component(site "${installed_module}" DIRECTORY)
  step("import the installed Python module" ${CMAKE_COMMAND} -E env "PYTHONPATH=${site}" "${PYTHON}" -c
       "import sys, derrick; assert derrick.__file__.startswith(sys.argv[1]), derrick.__file__; derrick.HoistPlant(derrick.Rig('prototype', pipes=0))"
       "${site}")
endif()
expect_copies("example job files" "${SOURCE_DIR}/examples" "${prefix}/${DATADIR}/derrick/examples" "*")
foreach(library lib solvers identification estimators)
  expect_copies("${library} headers" "${SOURCE_DIR}/${library}/include" "${prefix}/${INCLUDEDIR}" "*.h")
endforeach()

# The exported targets must name their dependencies by target, for the package config to find on
# the consumer's machine: an absolute path (a found library such as /usr/lib/.../libmatio.so, or
# an include directory in the source tree) would tie the package to the machine that built it.
file(GLOB exported "${prefix}/${LIBDIR}/cmake/derrick/derrickTargets*.cmake")
if(NOT exported)
  message(FATAL_ERROR "install test: no derrickTargets*.cmake under ${prefix}/${LIBDIR}/cmake/derrick")
endif()
foreach(f ${exported})
  # A property value ("a;b;$<LINK_ONLY:c>") with an item that starts with '/'; read as one string,
  # since a line split into a CMake list would lose the ';' before the item.
  file(READ "${f}" text)
  string(REGEX MATCH "  (INTERFACE|IMPORTED)_[A-Z_]+ \"([^\"\n]*[;:>])?/[^\"\n]*" absolute "${text}")
  if(absolute)
    message(FATAL_ERROR "install test: ${f} names an absolute path:\n${absolute}")
  endif()
endforeach()
message(STATUS "install test: the exported targets name no absolute path")

set(configure_args
  -S "${SRC}/consumer" -B "${consumer_bin}" -G "${GENERATOR}"
  "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
  "-DCMAKE_PREFIX_PATH=${prefix}"
  "-DEXPECTED_PREFIX=${prefix}"
  "-DEXPECTED_VERSION=${EXPECTED_VERSION}"
  # Only the prefix may provide derrick: no package registries.
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF)
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_COMPILER_LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER}")
endif()
if(BUILD_TYPE)
  list(APPEND configure_args "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}")
endif()
if(CXX_FLAGS)
  list(APPEND configure_args "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
endif()
if(EXE_LINKER_FLAGS)
  list(APPEND configure_args "-DCMAKE_EXE_LINKER_FLAGS=${EXE_LINKER_FLAGS}")
endif()
step("configure consumer" ${CMAKE_COMMAND} ${configure_args})
step("build consumer" ${CMAKE_COMMAND} --build "${consumer_bin}")
foreach(library core solvers identification estimators)
  step("run ${library}_consumer" "${consumer_bin}/${library}_consumer")
endforeach()
