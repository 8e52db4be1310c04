# derrick::solvers — filled by its own issue (see issues). Until then an interface target that carries
# its dependencies, so that dependents can already link it.
add_library(derrick_solvers INTERFACE)
add_library(derrick::solvers ALIAS derrick_solvers)
set_target_properties(derrick_solvers PROPERTIES EXPORT_NAME solvers)
target_link_libraries(derrick_solvers INTERFACE derrick_core)
install(TARGETS derrick_solvers EXPORT derrickTargets)
target_link_libraries(derrick_solvers INTERFACE $<BUILD_INTERFACE:Ceres::ceres>)
