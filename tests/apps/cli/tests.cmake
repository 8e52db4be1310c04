# cli.*: the real `derrick` program, run by tests/apps/cli/expect_exit.cmake. They check what a user
# sees (DESIGN.md §5-§6): the exit code (0 ok, 2 bad input), that the error on stderr names the file,
# line and key, and that a bad job writes nothing at all (no output folder, no staging folder).
# The bad job files are tests/apps/cli/fixtures/*.toml, each minimal.toml with one mistake.
if(TARGET derrick_cli)
  set(DERRICK_CLI_FIXTURES ${CMAKE_CURRENT_LIST_DIR}/fixtures)

  # derrick_cli_test(<name> EXIT <n> ARGS <arg>... [STDOUT <text>...] [STDERR <text>...]
  #                  [FILES <file>...] [NO_FILES <glob>...] [NOTHING_WRITTEN])
  function(derrick_cli_test name)
    cmake_parse_arguments(T "NOTHING_WRITTEN" "EXIT" "ARGS;STDOUT;STDERR;FILES;NO_FILES" ${ARGN})
    list(JOIN T_ARGS "|" args)
    list(JOIN T_STDOUT "|" stdout)
    list(JOIN T_STDERR "|" stderr)
    list(JOIN T_FILES "|" files)
    list(JOIN T_NO_FILES "|" no_files)
    set(nothing OFF)
    if(T_NOTHING_WRITTEN)
      set(nothing ON)
    endif()
    add_test(NAME cli.${name}
      COMMAND ${CMAKE_COMMAND}
        -DEXE=$<TARGET_FILE:derrick_cli>
        "-DARGS=${args}"
        -DWORK=${PROJECT_BINARY_DIR}/tests/cli_work/${name}
        -DEXPECT_EXIT=${T_EXIT}
        "-DEXPECT_STDOUT=${stdout}"
        "-DEXPECT_STDERR=${stderr}"
        "-DEXPECT_FILES=${files}"
        "-DEXPECT_NO_FILES=${no_files}"
        -DEXPECT_NOTHING_WRITTEN=${nothing}
        -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake)
    # The demo tunes through 200 000 RK4 steps per simulation: seconds in release, minutes under ASan.
    set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 900)
  endfunction()

  # Bad job files: exit 2, the error names the file:line and the key, nothing is written. The
  # first ones run without --out, so the default out/<job name>/ is checked too (the program runs
  # in an empty scratch folder).
  derrick_cli_test(simulate_unknown_key_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/unknown_key.toml
    STDERR "unknown_key.toml:16:" "[simulation.durration] unknown key")
  derrick_cli_test(simulate_wrong_type_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/wrong_type.toml
    STDERR "wrong_type.toml:14:" "[simulation.dt] expected a number")
  derrick_cli_test(simulate_negative_mass_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/negative_mass.toml
    STDERR "negative_mass.toml:10:" "[rig.override.m_top]")
  derrick_cli_test(simulate_zero_dt_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/zero_dt.toml --out out/zero_dt
    STDERR "zero_dt.toml:14:" "[simulation.dt]" "> 0")
  derrick_cli_test(simulate_sample_time_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/sample_time.toml --out out/sample_time
    STDERR "sample_time.toml:16:" "[simulation.sample_time]" "not an integer multiple of dt")
  derrick_cli_test(simulate_unknown_unit_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/unknown_unit.toml --out out/unknown_unit
    STDERR "unknown_unit.toml:20:" "[scenario.rotary_speed_reference]" "unknown unit 'rpn'")
  derrick_cli_test(simulate_malformed_toml_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/malformed.toml --out out/malformed
    STDERR "malformed.toml:6:9: not valid TOML")
  derrick_cli_test(simulate_missing_file_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/no_such_job.toml --out out/missing
    STDERR "no_such_job.toml: cannot open the job file")
  derrick_cli_test(simulate_without_job_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate)

  # Good runs: the fixtures' common base, --help, and the demo.
  derrick_cli_test(simulate_minimal_ok EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml
    FILES out/cli_minimal/summary.json out/cli_minimal/report.md out/cli_minimal/timeseries.csv)
  # --set: an override lands in the job (and in summary.json), and its bad value is named as typed.
  derrick_cli_test(simulate_set_ok EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --set simulation.duration=0.5 --set name=cli_set
    FILES out/cli_set/summary.json)
  derrick_cli_test(simulate_set_bad_value_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --set simulation.duration=soon
    STDERR "(--set simulation.duration=soon): [simulation.duration] expected a number")
  derrick_cli_test(simulate_set_not_an_assignment_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --set duration
    STDERR "--set duration: expected key=value")
  derrick_cli_test(simulate_help_exit0 EXIT 0 NOTHING_WRITTEN
    ARGS simulate --help
    STDOUT "rotary_speed_reference" "[simulation]" "sample_time" "[[scenario.switch]]")
  derrick_cli_test(demo_exit0 EXIT 0
    ARGS demo --out demo_out
    STDOUT "tune the vertical CPID" "ISE [(m/s)^2.s]" "tuned"
    FILES demo_out/summary.json demo_out/report.md demo_out/tuned.toml demo_out/responses_tripping_up.csv
          demo_out/cost.png)

  # tune: a small good job, its help, and bad jobs that must write nothing.
  derrick_cli_test(tune_minimal_ok EXIT 0
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_minimal.toml
    FILES out/cli_tune_minimal/summary.json out/cli_tune_minimal/tuned.toml out/cli_tune_minimal/report.md
          out/cli_tune_minimal/responses_spin_up.csv out/cli_tune_minimal/cost.png)
  derrick_cli_test(tune_help_exit0 EXIT 0 NOTHING_WRITTEN
    ARGS tune --help
    STDOUT "[[parameter]]" "relative_range" "[schedule]" "[requirements]" "appendix_b")
  derrick_cli_test(tune_without_job_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune)
  derrick_cli_test(tune_unknown_key_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_unknown_key.toml
    STDERR "tune_unknown_key.toml:" "max_iteration")
  derrick_cli_test(tune_not_a_gain_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_not_a_gain.toml
    STDERR "'omega0' is not a tunable gain of a pi controller")
  derrick_cli_test(tune_outside_bounds_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_outside_bounds.toml
    STDERR "outside its bounds")
  derrick_cli_test(tune_rejected_start_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_rejected_start.toml
    STDERR "scenario 'spin_up' cannot be simulated with the initial gains" "wc")
  # identify: a small good job, its help, and bad jobs that write nothing.
  derrick_cli_test(identify_minimal_ok EXIT 0
    ARGS identify ${DERRICK_CLI_FIXTURES}/identify_minimal.toml
    FILES out/cli_identify_minimal/summary.json out/cli_identify_minimal/models.json
          out/cli_identify_minimal/report.md out/cli_identify_minimal/compare_oe22.png)
  derrick_cli_test(identify_help_exit0 EXIT 0 NOTHING_WRITTEN
    ARGS identify --help
    STDOUT "[[experiment]]" "[[model]]" "pwlinear(N)" "witsml")
  derrick_cli_test(identify_bad_nf_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${DERRICK_CLI_FIXTURES}/identify_bad_nf.toml
    STDERR "identify_bad_nf.toml:19:" "[model[0].nf] expected an integer in 0..50, got 99")
  # Issue 13, item 10: a folder as the job, an unknown subcommand.
  derrick_cli_test(job_path_is_a_folder_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}
    STDERR "fixtures: is a folder; expected a job file")
  derrick_cli_test(unknown_subcommand_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulat ${DERRICK_CLI_FIXTURES}/minimal.toml
    STDERR "unknown subcommand 'simulat'; expected one of demo, simulate")
  derrick_cli_test(identify_bad_model_type_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${DERRICK_CLI_FIXTURES}/identify_bad_model_type.toml
    STDERR "identify_bad_model_type.toml:" "type")
  derrick_cli_test(identify_bad_solver_method_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${DERRICK_CLI_FIXTURES}/identify_bad_solver_method.toml
    STDERR "method" "bounded_lm")
  derrick_cli_test(identify_missing_file_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${DERRICK_CLI_FIXTURES}/identify_missing_file.toml
    STDERR "no_such_log.las")

  # optimize, fit-rop and observers: a good optimisation, an infeasible one (exit 1, reported),
  # bad units and a missing channel (exit 2, nothing written), and the help texts.
  derrick_cli_test(optimize_bit_run_ok EXIT 0
    ARGS optimize ${PROJECT_SOURCE_DIR}/examples/optimize_bit_run.toml --out out/bit_run
    STDOUT "converged"
    FILES out/bit_run/summary.json out/bit_run/schedule.csv out/bit_run/report.md)
  derrick_cli_test(tune_iteration_limit_exit1 EXIT 1
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_iteration_limit.toml --quiet
    STDERR "derrick tune: cli_tune_iteration_limit: iteration limit" "not converged" "tuned.toml"
    FILES out/cli_tune_iteration_limit/summary.json out/cli_tune_iteration_limit/tuned.toml)
  # Issue 13, item 6: crossed limits are bad input; a sound but infeasible problem is a job that failed.
  derrick_cli_test(optimize_crossed_limits_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS optimize ${DERRICK_CLI_FIXTURES}/optimize_crossed_limits.toml
    STDERR "optimize_crossed_limits.toml:5:" "[limits.min_wob]" "above max_wob")
  derrick_cli_test(optimize_infeasible_exit1 EXIT 1
    ARGS optimize ${DERRICK_CLI_FIXTURES}/optimize_infeasible.toml
    STDOUT "infeasible"
    STDERR "not optimal" "run (infeasible)"
    FILES out/cli_optimize_infeasible/summary.json out/cli_optimize_infeasible/report.md)
  derrick_cli_test(optimize_bad_unit_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS optimize ${DERRICK_CLI_FIXTURES}/optimize_bad_unit.toml
    STDERR "optimize_bad_unit.toml:" "max_wob")
  derrick_cli_test(fit_rop_bad_solver_tolerance_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${DERRICK_CLI_FIXTURES}/fit_rop_bad_solver_tolerance.toml
    STDERR "optimality_tolerance" "> 0")
  derrick_cli_test(fit_rop_missing_channel_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${DERRICK_CLI_FIXTURES}/fit_rop_missing_channel.toml
    STDERR "fit_rop_missing_channel.toml:" "Penetration")
  derrick_cli_test(observers_help_exit0 EXIT 0 NOTHING_WRITTEN
    ARGS observers --help
    STDOUT "[observers]" "joint_ekf")
  derrick_cli_test(optimize_help_exit0 EXIT 0 NOTHING_WRITTEN
    ARGS optimize --help
    STDOUT "[limits]" "stick_slip")
  # --plots png|svg|all|none on every subcommand: the images written, and a bad value (exit 2,
  # the option and the allowed values named, nothing written).
  derrick_cli_test(simulate_plots_default_png EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml
    FILES out/cli_minimal/rotary_speeds.png
    NO_FILES out/cli_minimal/*.svg)
  derrick_cli_test(simulate_plots_svg EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --plots svg
    FILES out/cli_minimal/rotary_speeds.svg
    NO_FILES out/cli_minimal/*.png)
  derrick_cli_test(simulate_plots_all EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --plots all
    FILES out/cli_minimal/rotary_speeds.png out/cli_minimal/rotary_speeds.svg)
  derrick_cli_test(simulate_plots_none EXIT 0
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --plots none
    FILES out/cli_minimal/summary.json out/cli_minimal/report.md out/cli_minimal/timeseries.csv
    NO_FILES out/cli_minimal/*.png out/cli_minimal/*.svg)
  derrick_cli_test(tune_plots_none EXIT 0
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_minimal.toml --plots none
    FILES out/cli_tune_minimal/summary.json out/cli_tune_minimal/report.md out/cli_tune_minimal/tuned.toml
    NO_FILES out/cli_tune_minimal/*.png out/cli_tune_minimal/*.svg)
  derrick_cli_test(tune_plots_svg EXIT 0
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_minimal.toml --plots svg
    FILES out/cli_tune_minimal/cost.svg out/cli_tune_minimal/response_spin_up.svg
    NO_FILES out/cli_tune_minimal/*.png)
  derrick_cli_test(simulate_plots_bad_value_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS simulate ${DERRICK_CLI_FIXTURES}/minimal.toml --plots jpg
    STDERR "--plots" "'jpg' is not one of png, svg, all, none")
  derrick_cli_test(tune_plots_bad_value_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_minimal.toml --plots=PNG
    STDERR "--plots" "'PNG' is not one of png, svg, all, none")
  # Issue 13, item 9: quotes in --out reached gnuplot's script; the file names are now arguments.
  derrick_cli_test(tune_out_path_with_quotes EXIT 0
    ARGS tune ${DERRICK_CLI_FIXTURES}/tune_minimal.toml --out "q''x" --plots all
    FILES "q''x/summary.json" "q''x/cost.png" "q''x/cost.svg"
    NO_FILES "q'" "q'.svg" "q'.png")
  foreach(sub demo simulate tune identify observers fit-rop optimize)
    derrick_cli_test(${sub}_help_documents_plots EXIT 0 NOTHING_WRITTEN
      ARGS ${sub} --help
      STDOUT "--plots" "png|svg|all|none" "none (no figures")
  endforeach()
endif()
