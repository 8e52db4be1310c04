// Grey-box models (issue 15): the cost of one simulation per sample, the cascaded tanks written as
// expressions in a job file against the same model in C++ (identification/cascaded_tanks_model.h),
// in double (a free run) and in Jets (the sensitivities a fit's Jacobian needs), and the torsional
// rig model's. Medians of repeated runs, measured in this run; it prints and writes JSON and
// asserts nothing (DESIGN.md §7).
//
//   build/release/benchmarks/greybox_benchmark [out.json]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/cascaded_tanks_model.h"
#include "derrick/identification/expression_model.h"
#include "derrick/identification/greybox_fit.h"
#include "derrick/identification/torsional_rig_model.h"

namespace id = derrick::identification;

namespace {

// The median wall time of `run` over `repeats`, in ns per sample.
double NsPerSample(int repeats, int samples, const std::function<void()>& run) {
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    run();
    t.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / samples);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "greybox_benchmark.json";
  // The benchmark's record length and sampling: 1024 samples at 4 s, RK4 at 1 s (4 substeps).
  id::GreyBoxRecord tanks;
  tanks.name = "tanks";
  tanks.sample_time = 4.0;
  const int n = 1024, substeps = 4;
  tanks.inputs.assign(1, std::vector<double>(n));
  for (int k = 0; k < n; ++k) tanks.inputs[0][k] = 4.0 + 3.0 * std::sin(0.01 * k) + ((k / 64) % 2 ? 2.0 : 0.0);
  tanks.outputs.assign(1, {});
  tanks.initial_state = {3.0, 4.0};
  const std::vector<double> p = {0.046, 0.049, 0.035, 0.032, 1.0, 5.8, 10.0, -1.9};
  const auto cpp = id::MakeCascadedTanksModel();
  const auto expr = id::MakeExpressionModel(id::CascadedTanksExpressions());
  const int repeats = 31;
  auto free_run = [&](const id::GreyBoxModel& m) {
    return NsPerSample(repeats, n, [&] { id::SimulateGreyBox(m, p, tanks, tanks.initial_state, substeps); });
  };
  auto jacobian = [&](const id::GreyBoxModel& m) {
    return NsPerSample(repeats / 3, n, [&] { id::GreyBoxSensitivities(m, p, tanks, tanks.initial_state, substeps); });
  };
  const double cpp_double = free_run(*cpp), expr_double = free_run(*expr);
  const double cpp_jet = jacobian(*cpp), expr_jet = jacobian(*expr);

  // The torsional rig (Stribeck law) on 4 s at 1 kHz, 2 substeps: the UFRJ example's record.
  id::GreyBoxRecord rig;
  rig.name = "rig";
  rig.sample_time = 1e-3;
  const int m = 4000;
  rig.inputs.assign(2, std::vector<double>(m, 550.0));
  for (int k = 0; k < m; ++k) rig.inputs[0][k] = 8.7 + 3.0 * std::sin(2 * M_PI * 2.8 * k * 1e-3);
  rig.outputs.assign(2, {});
  rig.initial_state = {1.5, 8.7};
  const auto model = id::MakeTorsionalRigModel(id::BitLaw::kStribeck, id::BitLawScaling::kConstant);
  const std::vector<double> q = {6.7e-5, 0.13, 0.19, 0.05, 2.6, 0.0, 18.5, 0.015};
  const double rig_double =
      NsPerSample(repeats, m, [&] { id::SimulateGreyBox(*model, q, rig, rig.initial_state, 2); });
  const double rig_jet =
      NsPerSample(repeats / 3, m, [&] { id::GreyBoxSensitivities(*model, q, rig, rig.initial_state, 2); });

  std::printf("Grey-box simulation cost per sample (median of %d runs; RK4 substeps per sample in brackets)\n", repeats);
  std::printf("%-44s %12s %18s\n", "model", "double [ns]", "Jet sens. [ns]");
  std::printf("%-44s %12.1f %18.1f\n", "cascaded tanks, C++ (4)", cpp_double, cpp_jet);
  std::printf("%-44s %12.1f %18.1f\n", "cascaded tanks, expressions in the job (4)", expr_double, expr_jet);
  std::printf("%-44s %12.2f %18.2f\n", "ratio expressions / C++", expr_double / cpp_double, expr_jet / cpp_jet);
  std::printf("%-44s %12.1f %18.1f\n", "torsional rig, Stribeck law, C++ (2)", rig_double, rig_jet);
  nlohmann::json j = {{"tanks_cpp_double_ns_per_sample", cpp_double},
                      {"tanks_expression_double_ns_per_sample", expr_double},
                      {"tanks_cpp_jet_ns_per_sample", cpp_jet},
                      {"tanks_expression_jet_ns_per_sample", expr_jet},
                      {"ratio_double", expr_double / cpp_double},
                      {"ratio_jet", expr_jet / cpp_jet},
                      {"rig_double_ns_per_sample", rig_double},
                      {"rig_jet_ns_per_sample", rig_jet}};
  std::ofstream(out) << j.dump(2) << "\n";
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
