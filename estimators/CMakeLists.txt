# derrick::estimators: observers of the torsional drill string (bit speed, 7.2.1), the rock-stiffness
# and torque-on-bit estimators (7.2.2), and their gain syntheses (binomial, pole placement, Kalman).
# Installed as derrick::estimators (dense and sparse Eigen, and derrick::solvers for the MHE).
file(GLOB_RECURSE DERRICK_ESTIMATORS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(derrick_estimators STATIC ${DERRICK_ESTIMATORS_SOURCES})
derrick_export_library(derrick_estimators estimators)
# The moving-horizon estimator solves its window with the project's least-squares engine.
target_link_libraries(derrick_estimators PUBLIC derrick_core PRIVATE derrick_solvers)
target_compile_options(derrick_estimators PRIVATE -Wall -Wextra)
