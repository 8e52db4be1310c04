cmake_minimum_required(VERSION 3.20)
project(derrick VERSION 0.1.0 LANGUAGES CXX)

# derrick: modelling, tuning, identification, estimation and optimisation for drilling rigs.
# Targets: derrick::core (lib/, Eigen only), derrick::solvers, derrick::identification,
# derrick::estimators, and the `derrick` command-line program (apps/).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DERRICK_BUILD_TESTS "Build the Catch2 tests" ON)
option(DERRICK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(DERRICK_BUILD_APPS "Build the derrick command-line program" ON)
option(DERRICK_BUILD_FUZZERS "Build the libFuzzer targets of the parsers (clang; the fuzz preset)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Ceres is needed by the solvers and by the tests that differentiate through the models with ceres::Jet.
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)

add_subdirectory(lib)
add_subdirectory(solvers)
add_subdirectory(identification)
add_subdirectory(estimators)
if(DERRICK_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(DERRICK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
if(DERRICK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(DERRICK_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2 REQUIRED)
  add_subdirectory(tests)
endif()

# --- install and export a CMake package: find_package(derrick) then link derrick::core ---
include(CMakePackageConfigHelpers)
install(EXPORT derrickTargets NAMESPACE derrick:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/derrick)
configure_package_config_file(cmake/derrickConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/derrickConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/derrick)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/derrickConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/derrickConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/derrickConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/derrick)
