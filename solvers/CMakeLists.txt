# derrick::solvers: offline controller tuning (Ceres Levenberg–Marquardt over the simulation as the
# residual evaluator), step-response requirement tuning (NLopt, Ipopt) and their shared adapters.
# The only code besides identification/ that includes Ceres, Ipopt or NLopt headers.
#
# Built for the build tree only (the apps, tests and benchmarks link it); it is not in the installed
# package, whose consumers get derrick::core, because its Ceres/Ipopt/NLopt link interface would
# have to be re-found by every consumer.
file(GLOB_RECURSE DERRICK_SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
find_package(Threads REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt QUIET CONFIG)
# CHOLMOD for the sparse normal equations of a gain schedule (Eigen's CholmodSupport wraps it).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(derrick_solvers STATIC ${DERRICK_SOLVERS_SOURCES})
add_library(derrick::solvers ALIAS derrick_solvers)
target_include_directories(derrick_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(derrick_solvers PUBLIC derrick_core Ceres::ceres Threads::Threads)
target_include_directories(derrick_solvers PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(derrick_solvers PRIVATE ${CHOLMOD_LIBRARY})
if(TARGET NLopt::nlopt)
  target_link_libraries(derrick_solvers PRIVATE NLopt::nlopt PkgConfig::IPOPT)
else()
  target_link_libraries(derrick_solvers PRIVATE nlopt PkgConfig::IPOPT)
endif()
target_compile_options(derrick_solvers PRIVATE -Wall -Wextra)
