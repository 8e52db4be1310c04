# derrick_app_support: the output side of the `derrick` program (DESIGN.md §5, §6): the all-or-nothing
# output directory, CSV time series, gnuplot figures, summary.json, report.md, progress and timing.
# No modelling code. Code includes it as "support/<file>.h".
add_library(derrick_app_support STATIC
  contour.cc
  child_process.cc
  csv_writer.cc
  embedding.cc
  exact_json.cc
  interrupt_cleanup.cc
  log_band_axis.cc
  output_directory.cc
  output_manifest.cc
  plot.cc
  progress.cc
  report.cc
  sha256.cc
  summary.cc
  terminal_table.cc)
target_include_directories(derrick_app_support PUBLIC ${PROJECT_SOURCE_DIR}/apps)
find_package(Threads REQUIRED)
target_link_libraries(derrick_app_support PUBLIC derrick_core nlohmann_json::nlohmann_json Threads::Threads)
target_compile_features(derrick_app_support PUBLIC cxx_std_20)
target_compile_options(derrick_app_support PRIVATE -Wall -Wextra)
# The version written into every summary.json.
target_compile_definitions(derrick_app_support PRIVATE DERRICK_VERSION="${PROJECT_VERSION}")
