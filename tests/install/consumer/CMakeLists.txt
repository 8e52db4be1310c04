# A project outside the derrick tree that knows derrick only as an installed CMake package.
cmake_minimum_required(VERSION 3.20)
project(derrick_consumer LANGUAGES CXX)

find_package(derrick REQUIRED)

# derrick must come from the scratch prefix, with the version of the tree that was installed.
if(DEFINED EXPECTED_PREFIX)
  file(REAL_PATH "${EXPECTED_PREFIX}" expected_prefix)
  file(REAL_PATH "${derrick_DIR}" found_dir)
  string(FIND "${found_dir}" "${expected_prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "derrick was found in ${derrick_DIR}, not under ${EXPECTED_PREFIX}")
  endif()
endif()
if(DEFINED EXPECTED_VERSION AND NOT derrick_VERSION VERSION_EQUAL EXPECTED_VERSION)
  message(FATAL_ERROR "derrick_VERSION is '${derrick_VERSION}', expected ${EXPECTED_VERSION}")
endif()
foreach(library core solvers identification estimators)
  if(NOT TARGET derrick::${library})
    message(FATAL_ERROR "find_package(derrick) did not define derrick::${library}")
  endif()
  # One program per library, linked to that target alone: its link interface must bring in
  # everything it needs (derrick::core for all of them, derrick::solvers for identification).
  add_executable(${library}_consumer ${library}_consumer.cc)
  target_link_libraries(${library}_consumer PRIVATE derrick::${library})
endforeach()
