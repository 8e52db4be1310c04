# Issue 19: a [sweep] shared out over the ranks of an mpirun launch gives the numbers of the run
# without MPI (every collected number but the wall time, bit for bit), for 1, 2 and 3 ranks; a rank
# killed in the middle leaves no output folder. Only where MPI was found and mpirun is installed.
find_program(DERRICK_MPIRUN mpirun)
if(MPI_CXX_FOUND AND DERRICK_MPIRUN)
  # As root (a CI container) OpenMPI refuses to start without being told; --oversubscribe lets 3
  # ranks run on 2 cores.
  set(mpi_flags --oversubscribe)
  execute_process(COMMAND id -u OUTPUT_VARIABLE uid OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(uid STREQUAL "0")
    list(APPEND mpi_flags --allow-run-as-root)
  endif()
  string(REPLACE ";" " " mpi_flags_text "${mpi_flags}")
  # OpenMPI leaks its own buffers and those of the plugins it unloads at MPI_Finalize (LeakSanitizer
  # lists them from libmpi and from modules already unmapped, which no suppression can name): leak
  # detection is off for the runs under mpirun only. The same sweep code runs with it on in the
  # tests without MPI (tests/apps/job/sweep_test.cc).
  set(mpi_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  foreach(np 1 2 3)
    add_test(NAME cluster.sweep_matches_without_mpi_np${np}
             COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:derrick_cli> -DMPIRUN=${DERRICK_MPIRUN}
                     "-DMPI_FLAGS=${mpi_flags_text}" -DNP=${np} -DJOB=${PROJECT_SOURCE_DIR}/examples/sweep_prototype_pi.toml
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cluster_work/np${np}
                     -P ${CMAKE_CURRENT_LIST_DIR}/sweep_matches.cmake
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(cluster.sweep_matches_without_mpi_np${np} PROPERTIES LABELS cluster TIMEOUT 120
                         ENVIRONMENT "${mpi_env}")
  endforeach()
  # Least squares shared over the ranks (solvers/distributed.h): a robust tune (8 scenarios, the
  # residual blocks shared), a scheduled tune (3 gain sets, sparse normal equations, and the
  # dense cross-check's second solve), a multi-start identification (the starts shared, and a two-record
  # fit's experiments, a grey-box fit's starts), shortened to fractions of a second (the ASan preset runs them too), and the FORGE ROP fits (the windows shared).
  add_executable(compare_summaries ${CMAKE_CURRENT_LIST_DIR}/compare_summaries.cc)
  target_link_libraries(compare_summaries PRIVATE nlohmann_json::nlohmann_json)
  set(robust_tune tune examples/tune_robust_cpid.toml --set scenario.0.duration=0.2 --set tune.max_iterations=3
                  "--set=robust.pipes=[0, 300]" "--set=robust.mass_factors=[0.8, 1.2]")
  set(scheduled_tune tune examples/tune_scheduled_cpid.toml --set tune.max_iterations=2 --set scenario.0.duration=0.1
                     "--set=schedule.pipes=[0, 150, 300]")
  set(multi_start identify tests/cluster/identify_multi_start.toml)
  # A grey-box fit's starts shared over the ranks (derrick's own hoist on simulated logs).
  set(greybox_starts identify examples/identify_prototype_greybox.toml --set greybox.starts=3 --set greybox.max_iterations=4)
  set(jobs robust_tune scheduled_tune multi_start greybox_starts)
  # fit-rop's windows x models on a real log, where the shared data folder is (it is never copied).
  if(EXISTS ${PROJECT_SOURCE_DIR}/../shared/data/utah_forge_58-32/Well_58-32.csv)
    set(rop_windows fit-rop examples/forge_rop_fit.toml)
    list(APPEND jobs rop_windows)
  endif()
  foreach(job IN LISTS jobs)
    foreach(np 1 2 3)
      add_test(NAME cluster.${job}_matches_without_mpi_np${np}
               COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:derrick_cli> -DMPIRUN=${DERRICK_MPIRUN}
                       "-DMPI_FLAGS=${mpi_flags_text}" -DNP=${np} "-DARGS=${${job}}"
                       -DCOMPARE=$<TARGET_FILE:compare_summaries>
                       -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cluster_work/${job}_np${np}
                       -P ${CMAKE_CURRENT_LIST_DIR}/solve_matches.cmake
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(cluster.${job}_matches_without_mpi_np${np} PROPERTIES LABELS cluster TIMEOUT 300
                           ENVIRONMENT "${mpi_env}")
    endforeach()
  endforeach()
  # `derrick launch` runs the same sweep (its answers are mpirun's) and passes bad input on as 2.
  add_test(NAME cluster.launch_sweep_matches_without_mpi
           COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:derrick_cli> -DMPIRUN=${DERRICK_MPIRUN} -DLAUNCH=1
                   "-DMPI_FLAGS=${mpi_flags_text}" -DNP=2 -DJOB=${PROJECT_SOURCE_DIR}/examples/sweep_prototype_pi.toml
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cluster_work/launch_np2
                   -P ${CMAKE_CURRENT_LIST_DIR}/sweep_matches.cmake
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME cluster.launch_bad_input_exits_2
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:derrick_cli> -DEXPECT_EXIT=2
                   "-DARGS=launch|--ranks|2|--launcher-option=--oversubscribe|simulate|missing_job.toml"
                   "-DEXPECT_STDERR=missing_job.toml: cannot open the job file" -DEXPECT_NOTHING_WRITTEN=ON
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/cluster_work/launch_bad_input
                   -P ${PROJECT_SOURCE_DIR}/tests/apps/cli/expect_exit.cmake)
  set_tests_properties(cluster.launch_sweep_matches_without_mpi cluster.launch_bad_input_exits_2 PROPERTIES
                       LABELS cluster TIMEOUT 120 ENVIRONMENT "${mpi_env}")
  foreach(kind sweep tune)
    add_test(NAME cluster.rank_killed_writes_nothing_${kind}
             COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/rank_killed.sh $<TARGET_FILE:derrick_cli>
                     "${mpi_flags_text}" ${CMAKE_CURRENT_BINARY_DIR}/cluster_work/killed_${kind} ${kind}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(cluster.rank_killed_writes_nothing_${kind} PROPERTIES LABELS cluster TIMEOUT 180
                         ENVIRONMENT "${mpi_env}")
  endforeach()
endif()
