# The `derrick` command-line program. Job files → library calls → outputs; no modelling code here.
add_subdirectory(support)

# Job-file reading and the subcommands, as a library so the tests can run jobs end to end.
file(GLOB DERRICK_APP_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/job/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/simulate/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/tune/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/identify/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/observers/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/rop/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/cluster/*.cc)
add_library(derrick_app STATIC ${DERRICK_APP_SOURCES})
target_include_directories(derrick_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(derrick_app PUBLIC derrick_core derrick_solvers derrick_identification derrick_estimators derrick_app_support nlohmann_json::nlohmann_json)
# toml++ ships header-only in Debian 12; job/toml_implementation.cc compiles it once.
target_compile_definitions(derrick_app PRIVATE TOML_HEADER_ONLY=0)
# The patched copy of toml++ (top-level CMakeLists.txt), for the only two files that include it.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/job/job_table.cc ${CMAKE_CURRENT_SOURCE_DIR}/job/toml_implementation.cc
                            PROPERTIES INCLUDE_DIRECTORIES ${DERRICK_TOMLPP_PATCHED})
target_compile_options(derrick_app PRIVATE -Wall -Wextra)
# MPI (optional, found at the top level): sweeps share their cases across the ranks of an
# mpirun/srun launch (apps/cluster); without it derrick runs as one rank everywhere.
if(MPI_CXX_FOUND)
  target_link_libraries(derrick_app PRIVATE MPI::MPI_CXX)
  target_compile_definitions(derrick_app PRIVATE DERRICK_HAVE_MPI=1)
endif()

# `derrick demo` runs examples/tune_vertical_cpid.toml (the main job: tuning), embedded at build time so that the demo
# needs no file on disk and stays identical to the example.
set(DERRICK_DEMO_JOB ${PROJECT_SOURCE_DIR}/examples/tune_vertical_cpid.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DERRICK_DEMO_JOB})
file(READ ${DERRICK_DEMO_JOB} DERRICK_DEMO_TEXT)
set(DERRICK_IDENTIFY_JOB ${PROJECT_SOURCE_DIR}/examples/identify_prototype.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DERRICK_IDENTIFY_JOB})
file(READ ${DERRICK_IDENTIFY_JOB} DERRICK_IDENTIFY_TEXT)
configure_file(cli/demo_job.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/demo_job.h @ONLY)

add_executable(derrick_cli cli/main.cc)
target_include_directories(derrick_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(derrick_cli PRIVATE derrick_app CLI11::CLI11)
set_target_properties(derrick_cli PROPERTIES OUTPUT_NAME derrick_cli)
# Installed as the command its users type, `derrick` (issue 14: it installed as bin/derrick_cli);
# in the build tree it stays derrick_cli, beside the ./derrick script that builds and runs it.
install(PROGRAMS $<TARGET_FILE:derrick_cli> DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME derrick)
