# derrick_cli_test (tests/apps/cli/tests.cmake) runs ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake,
# which at the call is this folder: forward to the one script that checks a run.
include(${CMAKE_CURRENT_LIST_DIR}/../cli/expect_exit.cmake)
