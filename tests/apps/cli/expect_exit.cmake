# Runs the derrick program once and checks what it did (cmake -P; used by tests/apps/cli/tests.cmake).
#
#   -DEXE=<derrick_cli>          the program
#   -DARGS=a|b|c                 its arguments, separated by '|' (a ';' would be split by add_test)
#   -DWORK=<dir>                 scratch folder, emptied first; the program runs in it, so that the
#                                default output folder out/<job name>/ lands in it
#   -DEXPECT_EXIT=<n>            the exit code
#   -DEXPECT_STDOUT=a|b          substrings that stdout must contain (optional)
#   -DEXPECT_STDERR=a|b          substrings that stderr must contain (optional)
#   -DEXPECT_FILES=a|b           files that must exist afterwards, relative to WORK (optional)
#   -DEXPECT_NO_FILES=a|b        globs (relative to WORK, e.g. out/job/*.svg) that must match no file
#                                afterwards (optional)
#   -DEXPECT_NOTHING_WRITTEN=ON  WORK must still be empty afterwards: no output folder, no
#                                staging folder (*.partial-*), no temporary file (optional)
foreach(v EXE WORK EXPECT_EXIT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "expect_exit.cmake: -D${v}=... is required")
  endif()
endforeach()

string(REPLACE "|" ";" args "${ARGS}")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

# Below the test's own TIMEOUT (900 s, tests.cmake), so that a hang is reported here with its output;
# the demo tune takes about 100 s under ASan.
execute_process(
  COMMAND "${EXE}" ${args}
  WORKING_DIRECTORY "${WORK}"
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out
  ERROR_VARIABLE err
  TIMEOUT 840)

set(failures "")
if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
  string(APPEND failures "  exit code: expected ${EXPECT_EXIT}, got '${rc}'\n")
endif()

macro(check_contains stream text expected)
  if(NOT "${expected}" STREQUAL "")
    string(REPLACE "|" ";" _wanted "${expected}")
    foreach(w IN LISTS _wanted)
      string(FIND "${text}" "${w}" _at)
      if(_at EQUAL -1)
        string(APPEND failures "  ${stream} does not contain '${w}'\n")
      endif()
    endforeach()
  endif()
endmacro()
check_contains(stdout "${out}" "${EXPECT_STDOUT}")
check_contains(stderr "${err}" "${EXPECT_STDERR}")

if(DEFINED EXPECT_FILES AND NOT "${EXPECT_FILES}" STREQUAL "")
  string(REPLACE "|" ";" files "${EXPECT_FILES}")
  foreach(f IN LISTS files)
    if(NOT EXISTS "${WORK}/${f}")
      string(APPEND failures "  missing output file ${WORK}/${f}\n")
    endif()
  endforeach()
endif()

if(DEFINED EXPECT_NO_FILES AND NOT "${EXPECT_NO_FILES}" STREQUAL "")
  string(REPLACE "|" ";" globs "${EXPECT_NO_FILES}")
  foreach(g IN LISTS globs)
    file(GLOB_RECURSE unwanted RELATIVE "${WORK}" "${WORK}/${g}")
    if(unwanted)
      string(REPLACE ";" ", " unwanted "${unwanted}")
      string(APPEND failures "  expected no file matching ${g}, found: ${unwanted}\n")
    endif()
  endforeach()
endif()

if(EXPECT_NOTHING_WRITTEN)
  file(GLOB_RECURSE written LIST_DIRECTORIES true RELATIVE "${WORK}" "${WORK}/*")
  if(written)
    string(REPLACE ";" ", " written "${written}")
    string(APPEND failures "  expected nothing written into ${WORK}, found: ${written}\n")
  endif()
endif()

if(NOT failures STREQUAL "")
  string(REPLACE ";" " " shown "${args}")
  message(FATAL_ERROR "derrick ${shown}\n${failures}--- stdout:\n${out}--- stderr:\n${err}")
endif()
# Passed: the scratch folder is removed (a failure leaves it for inspection).
file(REMOVE_RECURSE "${WORK}")
message(STATUS "ok: exit ${rc}")
