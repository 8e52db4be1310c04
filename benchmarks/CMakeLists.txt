# Google Benchmark programs. They print and write JSON and assert nothing (DESIGN.md §7).
add_executable(model_benchmark model_benchmark.cc)
target_link_libraries(model_benchmark PRIVATE derrick::core benchmark::benchmark nlohmann_json::nlohmann_json)
add_executable(controller_benchmark controller_benchmark.cc)
target_link_libraries(controller_benchmark PRIVATE derrick::core benchmark::benchmark nlohmann_json::nlohmann_json)
