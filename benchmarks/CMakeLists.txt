# Google Benchmark programs. They print and write JSON and assert nothing (DESIGN.md §7).
add_executable(model_benchmark model_benchmark.cc)
target_link_libraries(model_benchmark PRIVATE derrick::core benchmark::benchmark nlohmann_json::nlohmann_json)
add_executable(controller_benchmark controller_benchmark.cc)
target_link_libraries(controller_benchmark PRIVATE derrick::core benchmark::benchmark nlohmann_json::nlohmann_json)
# End-to-end tuning benchmark: runs the tune job files of examples/ (needs the apps).
if(TARGET derrick_app)
  add_executable(tuning_benchmark tuning_benchmark.cc)
  target_link_libraries(tuning_benchmark PRIVATE derrick_app nlohmann_json::nlohmann_json)
  target_compile_definitions(tuning_benchmark PRIVATE DERRICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Identification: Hammerstein–Wiener fit time and parser throughput (issue 5).
add_executable(identification_benchmark identification_benchmark.cc)
target_link_libraries(identification_benchmark PRIVATE derrick::identification nlohmann_json::nlohmann_json)
# Observers: synthesis time and step cost against order (issue 6).
add_executable(observer_benchmark observer_benchmark.cc)
target_link_libraries(observer_benchmark PRIVATE derrick::estimators nlohmann_json::nlohmann_json)
# Drilling optimisation: Ipopt against the number of intervals, SLSQP beside it, and the FORGE ROP fit (issue 7).
add_executable(drilling_optimization_benchmark drilling_optimization_benchmark.cc)
target_link_libraries(drilling_optimization_benchmark PRIVATE derrick::identification derrick::solvers nlohmann_json::nlohmann_json)
target_compile_definitions(drilling_optimization_benchmark PRIVATE DERRICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# derrick's residuals of the demo tune job, for the SciPy side-by-side of benchmarks/scipy_demo (issue 12).
if(TARGET derrick_app)
  add_executable(demo_residuals demo_residuals.cc)
  target_link_libraries(demo_residuals PRIVATE derrick_app nlohmann_json::nlohmann_json)
  target_compile_definitions(demo_residuals PRIVATE DERRICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# Grey-box models: the simulation cost per sample, expressions against C++ (issue 15).
add_executable(greybox_benchmark greybox_benchmark.cc)
target_link_libraries(greybox_benchmark PRIVATE derrick::identification nlohmann_json::nlohmann_json)
# NARX against block-oriented models on a Duffing oscillator: error and time per fit (issue 17).
add_executable(narx_benchmark narx_benchmark.cc)
target_link_libraries(narx_benchmark PRIVATE derrick::identification nlohmann_json::nlohmann_json)
