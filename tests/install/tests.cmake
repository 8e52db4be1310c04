# install.find_package_consumer: install this build tree into a scratch prefix, then build and run
# a separate CMake project that uses it only through find_package(derrick) and derrick::core.
# It catches what the in-tree build cannot: a header that is not installed, an include path that
# points into the source tree, an exported target that names a dependency the package config does
# not find (find_dependency), a missing version file.
#
# The consumer is compiled with this tree's compiler, generator and flags: under the asan preset the
# installed static library carries sanitizer references, so the consumer must be built and linked
# with the same -fsanitize flags.
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSRC=${CMAKE_CURRENT_LIST_DIR}
    -DBIN=${PROJECT_BINARY_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DEXPECTED_VERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES LABELS install TIMEOUT 300)
