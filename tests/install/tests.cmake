# install.find_package_consumer: install this build tree into a scratch prefix, then build and run
# a separate CMake project that uses it only through find_package(derrick): one program per exported
# library (derrick::core, ::solvers, ::identification, ::estimators), each checking a computed
# result. It catches what the in-tree build cannot: a header that is not installed, an include path
# that points into the source tree, an exported target that names a dependency the package config
# does not find (find_dependency) or a library by its absolute path, a missing version file, and a
# missing bin/derrick or example folder.
#
# The consumer is compiled with this tree's compiler, generator and flags: under the asan preset the
# installed static library carries sanitizer references, so the consumer must be built and linked
# with the same -fsanitize flags. It is compiled through this tree's ccache too, if any, which keeps
# a rerun of the test quick (the scratch prefix and build are recreated every time).
add_test(NAME install.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSRC=${CMAKE_CURRENT_LIST_DIR}
    -DBIN=${PROJECT_BINARY_DIR}
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DBINDIR=${CMAKE_INSTALL_BINDIR}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DINCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR}
    -DDATADIR=${CMAKE_INSTALL_DATADIR}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -DCXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
    "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -DEXPECTED_VERSION=${PROJECT_VERSION}
    -DPYTHON=${Python3_EXECUTABLE}
    -P ${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
set_tests_properties(install.find_package_consumer PROPERTIES LABELS install TIMEOUT 300)
