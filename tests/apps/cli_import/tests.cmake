# cli.import_*: the real `derrick` program on data files (issue 13, items 4 and 10-13): what is
# checked when a job and its log are read, before anything runs or is written. Bad inputs exit 2
# naming the job file:line and key (or the data file) and write nothing; logs in the forms real
# files take (field-export CSV headers, a LAS or WITSML depth index, curves in units derrick does
# not know, MAT files with units) run. The fixtures are tests/apps/cli_import/fixtures/*; the MAT
# files come from fixtures/make_mat_fixtures.py. derrick_cli_test is tests/apps/cli/tests.cmake's
# (included first: the folders are read in sorted order).
if(TARGET derrick_cli AND COMMAND derrick_cli_test)
  set(IMPORT_FIXTURES ${CMAKE_CURRENT_LIST_DIR}/fixtures)

  # Item 4: a depth window of 0, below 0, or far below the log's spacing used to hang fit-rop;
  # these are refused when the job is read. The short timeout makes a regression fail, not hang.
  foreach(window zero negative tiny)
    derrick_cli_test(import_fit_rop_window_${window}_exit2 EXIT 2 NOTHING_WRITTEN
      ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_window_${window}.toml
      STDERR "fit_rop_window_${window}.toml:" "[fit.window]")
    set_tests_properties(cli.import_fit_rop_window_${window}_exit2 PROPERTIES TIMEOUT 60)
  endforeach()
  derrick_cli_test(import_fit_rop_window_tiny_says_spacing EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_window_tiny.toml
    STDERR "fit_rop_window_tiny.toml:11:" "[fit.window]" "mean depth spacing" "rop_log_plain.csv")
  set_tests_properties(cli.import_fit_rop_window_tiny_says_spacing PROPERTIES TIMEOUT 60)
  derrick_cli_test(import_fit_rop_block_tiny_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_block_tiny.toml
    STDERR "fit_rop_block_tiny.toml:12:" "[fit.block_length]")
  set_tests_properties(cli.import_fit_rop_block_tiny_exit2 PROPERTIES TIMEOUT 60)

  # Item 10: messages that name the key or the file.
  derrick_cli_test(import_fit_rop_bit_diameter_zero_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_bit_diameter_zero.toml
    STDERR "fit_rop_bit_diameter_zero.toml:12:" "[fit.bit_diameter]" "expected a bit diameter of 1 ... 60 in")
  derrick_cli_test(import_fit_rop_one_row_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_one_row.toml
    STDERR "fit_rop_one_row.toml:4:" "[data.file]" "one_row.csv" "at least 2 rows")
  derrick_cli_test(import_identify_one_row_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${IMPORT_FIXTURES}/identify_one_row.toml
    STDERR "identify_one_row.toml:6:" "[experiment[0].file]" "one_row.csv" "at least 2 rows")
  derrick_cli_test(import_identify_mat_truncated_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS identify ${IMPORT_FIXTURES}/identify_mat_truncated.toml
    STDERR "step_log_truncated.mat" "truncated or corrupt")

  # Item 11: the depth index of a LAS or WITSML log is a column by its name.
  derrick_cli_test(import_fit_rop_las_depth_index_ok EXIT 0
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_las_depth_index.toml --plots none
    FILES out/cli_import_las/summary.json out/cli_import_las/rop_models.json)
  derrick_cli_test(import_fit_rop_witsml_depth_index_ok EXIT 0
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_witsml_depth_index.toml --plots none
    FILES out/cli_import_witsml/summary.json out/cli_import_witsml/rop_models.json)

  # Item 12: a unit derrick does not know matters only on a column the job uses.
  derrick_cli_test(import_fit_rop_witsml_unknown_unit_used_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_witsml_unknown_unit_used.toml
    STDERR "fit_rop_witsml_unknown_unit_used.toml:8:" "[data.rop]" "rop_log.xml" "'GAS'" "'Euc'" "units = {")
  derrick_cli_test(import_fit_rop_las_unknown_unit_used_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_las_unknown_unit_used.toml
    STDERR "fit_rop_las_unknown_unit_used.toml:7:" "[data.rotary_speed]" "rop_log.las" "'GAS'" "'EUC'")
  derrick_cli_test(import_fit_rop_csv_unknown_unit_used_exit2 EXIT 2 NOTHING_WRITTEN
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_csv_unknown_unit_used.toml
    STDERR "fit_rop_csv_unknown_unit_used.toml:9:" "[data.rop]" "rop_log_paren.csv" "'Total Gas'" "'Euc'")

  # Item 13: field-export CSV headers ("Depth(ft)", "weight on bit (k-lbs)", "Rotary Speed( rpm)"),
  # the units map on every format, MAT channels with units.
  derrick_cli_test(import_fit_rop_csv_paren_units_ok EXIT 0
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_csv_paren_units.toml --plots none
    FILES out/cli_import_csv_paren/summary.json)
  derrick_cli_test(import_fit_rop_csv_units_override_ok EXIT 0
    ARGS fit-rop ${IMPORT_FIXTURES}/fit_rop_csv_units_override.toml --plots none
    FILES out/cli_import_csv_override/summary.json)
  derrick_cli_test(import_identify_mat_units_ok EXIT 0
    ARGS identify ${IMPORT_FIXTURES}/identify_mat_units.toml --plots none
    FILES out/cli_import_mat_units/summary.json out/cli_import_mat_units/models.json)

  # The real Volve WITSML logs (item 12), where ../shared/data is installed.
  set(VOLVE ${PROJECT_SOURCE_DIR}/../shared/data/volve_witsml)
  if(EXISTS ${VOLVE}/F-4_GenTime_time_log_1_6_1_00022.xml AND EXISTS ${VOLVE}/F-4_ReamData_depth_log_2_1_1_00001.xml)
    derrick_cli_test(import_volve_gentime_identify_ok EXIT 0
      ARGS identify ${IMPORT_FIXTURES}/volve_gentime_identify.toml --plots none
      FILES out/cli_import_volve_gentime/summary.json)
    derrick_cli_test(import_volve_gentime_unknown_unit_used_exit2 EXIT 2 NOTHING_WRITTEN
      ARGS identify ${IMPORT_FIXTURES}/volve_gentime_unknown_unit_used.toml
      STDERR "volve_gentime_unknown_unit_used.toml:8:" "[experiment[0].output]" "F-4_GenTime_time_log_1_6_1_00022.xml"
             "'TOTGAS'" "'Euc'")
    derrick_cli_test(import_volve_reamdata_read_exit2_at_filter EXIT 2 NOTHING_WRITTEN
      ARGS fit-rop ${IMPORT_FIXTURES}/volve_reamdata_fit_rop.toml
      STDERR "[fit.min_samples]" "F-4_ReamData_depth_log_2_1_1_00001.xml" "0 of its 5 rows pass the off-bottom filter")
  else()
    message(STATUS "cli.import_volve_*: skipped, ${VOLVE} is absent")
  endif()
endif()
