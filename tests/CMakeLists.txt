# One Catch2 executable holds every *_test.cc under tests/, mirroring the source folders.
# Tests whose input is not on the machine (../shared/data, gnuplot, MPI) skip with DERRICK_SKIP
# (tests/skip.h), which ctest reports as skipped through the SKIP_REGULAR_EXPRESSION below.
include(Catch)
file(GLOB_RECURSE DERRICK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(NOT TARGET derrick_app)
  # Without the apps (DERRICK_BUILD_APPS=OFF) the tests of apps/ cannot link; leave them out.
  list(FILTER DERRICK_TEST_SOURCES EXCLUDE REGEX "/tests/apps/")
endif()
add_executable(derrick_tests catch_main.cc ${DERRICK_TEST_SOURCES})
# Ipopt: the bounded least-squares tests cross-check derrick's method against it (the target
# solvers/ found with cmake/FindIpopt.cmake).
find_package(Ipopt REQUIRED)
target_link_libraries(derrick_tests PRIVATE Ipopt::Ipopt)
target_include_directories(derrick_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(derrick_tests PRIVATE derrick::core derrick::solvers derrick::identification derrick::estimators Ceres::ceres Catch2::Catch2)
if(TARGET derrick_app)
  target_link_libraries(derrick_tests PRIVATE derrick_app)
endif()
target_compile_definitions(derrick_tests PRIVATE
  DERRICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DERRICK_BINARY_DIR="${PROJECT_BINARY_DIR}")
if(TARGET derrick_cli)
  add_dependencies(derrick_tests derrick_cli)  # tests/apps/support/interrupt_cleanup_test.cc runs it
endif()
catch_discover_tests(derrick_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: ")

# CLI tests and the install/consumer test are added by their own CMake files.
file(GLOB_RECURSE DERRICK_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests.cmake)
foreach(f ${DERRICK_TEST_CMAKE})
  include(${f})
endforeach()

# Every test case must be runnable by its ctest name (tests/support/check_test_names.cmake).
add_test(NAME test_names_runnable_by_ctest
         COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:derrick_tests> -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_test_names.cmake)
