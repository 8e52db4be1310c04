# derrick::solvers: offline controller tuning (Ceres Levenberg–Marquardt over the simulation as the
# residual evaluator), step-response requirement tuning (NLopt, Ipopt) and their shared adapters.
# The only code besides identification/ that includes Ceres, Ipopt or NLopt headers.
# Installed and exported as derrick::solvers; every dependency below is linked by a target name that
# cmake/derrickConfig.cmake.in finds again for the consumer (the private ones are in the link
# interface too: the library is static). The public headers include Ceres and Eigen only.
file(GLOB_RECURSE DERRICK_SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
find_package(Threads REQUIRED)
find_package(Ipopt REQUIRED)
# NLopt's own CMake package (libnlopt-cxx-dev), so that the consumer can find it again by name.
find_package(NLopt REQUIRED CONFIG)
# CHOLMOD for the sparse normal equations of a gain schedule (Eigen's CholmodSupport wraps it).
find_package(CHOLMOD REQUIRED)
add_library(derrick_solvers STATIC ${DERRICK_SOLVERS_SOURCES})
derrick_export_library(derrick_solvers solvers)
target_link_libraries(derrick_solvers PUBLIC derrick_core Ceres::ceres Threads::Threads)
target_link_libraries(derrick_solvers PRIVATE CHOLMOD::CHOLMOD NLopt::nlopt Ipopt::Ipopt)
target_compile_options(derrick_solvers PRIVATE -Wall -Wextra)
