# ctest runs each Catch test case by its name, which CMake's lists split at ';': a name holding one
# becomes a filter that matches nothing, and Catch passes it without running anything (26 test
# cases went unrun that way). This check fails on such a name.
# Catch's exit code here is the number of names listed, not a status: an empty list is the failure.
execute_process(COMMAND ${BIN} --list-test-names-only OUTPUT_VARIABLE names)
if(names STREQUAL "")
  message(FATAL_ERROR "could not list the test names of ${BIN}")
endif()
string(REPLACE "\n" "|" names "${names}")
string(FIND "${names}" ";" at)
if(NOT at EQUAL -1)
  string(SUBSTRING "${names}" ${at} 80 around)
  message(FATAL_ERROR "a Catch test name holds ';' (ctest would never run it): ...${around}")
endif()
