# Run with cmake -P (see tests.cmake). Inputs:
#   SRC   tests/install (holds consumer/)        BIN   the derrick build tree to install
#   WORK  scratch directory (wiped first)        GENERATOR, MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE,
#   CXX_FLAGS, EXE_LINKER_FLAGS: how the derrick tree was built   EXPECTED_VERSION: PROJECT_VERSION
# Every step must succeed; the first failure stops the test with its output.
cmake_minimum_required(VERSION 3.20)

foreach(var SRC BIN WORK GENERATOR CXX_COMPILER EXPECTED_VERSION)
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
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmdline "${ARGN}")
    message(FATAL_ERROR "install test: ${name} failed (${rc})\n  ${cmdline}\n${out}")
  endif()
  message(STATUS "install test: ${name} ok")
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install "${BIN}" --prefix "${prefix}")
# The program installs as `derrick` (not the build tree's derrick_cli), and runs from the prefix.
if(EXISTS "${BIN}/apps/derrick_cli")
  if(EXISTS "${prefix}/bin/derrick_cli" OR NOT EXISTS "${prefix}/bin/derrick")
    message(FATAL_ERROR "install test: the program must install as bin/derrick")
  endif()
  step("run the installed program" "${prefix}/bin/derrick" --help)
endif()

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
step("run consumer" "${consumer_bin}/derrick_consumer")
