# derrick::identification — filled by its own issue (see issues). Until then an interface target that carries
# its dependencies, so that dependents can already link it.
add_library(derrick_identification INTERFACE)
add_library(derrick::identification ALIAS derrick_identification)
set_target_properties(derrick_identification PROPERTIES EXPORT_NAME identification)
target_link_libraries(derrick_identification INTERFACE derrick_core)
install(TARGETS derrick_identification EXPORT derrickTargets)
