# derrick::estimators — filled by its own issue (see issues). Until then an interface target that carries
# its dependencies, so that dependents can already link it.
add_library(derrick_estimators INTERFACE)
add_library(derrick::estimators ALIAS derrick_estimators)
set_target_properties(derrick_estimators PROPERTIES EXPORT_NAME estimators)
target_link_libraries(derrick_estimators INTERFACE derrick_core)
install(TARGETS derrick_estimators EXPORT derrickTargets)
