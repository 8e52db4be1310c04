// ns per RK4 step of the plant models (issue 2 benchmark):
//   (a) the vertical hoist; (b) the drilling plant (vertical motion, 2-section string, stick-slip,
//   drag bit) against a plain hand-written loop of the same equations, in the same run;
//   (c) the torsional string with n = 10, 100 and 1000 elements.
// Run: build/release/benchmarks/model_benchmark [--benchmark_min_time=0.5] [--json out.json]
// It prints a table and writes JSON; it asserts nothing.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/rk4.h"
#include "drilling_operating_point.h"
#include "plain_drilling_step.h"
#include "recording_reporter.h"

namespace derrick::bench {
namespace {

void BM_Hoist(benchmark::State& state) {
  const auto plant = model::MakeHoistPlant<double>(model::FieldRig(), 100);
  auto x = plant.RestingState(-1.0, 0.0);
  const model::HoistInput<double> u{x[0], 0.0, 0.0};
  sim::Rk4<model::HoistPlant<double>> rk4(4);
  for (auto _ : state) {
    rk4.Step(plant, u, kDt, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_Hoist);

void BM_DrillingPlant(benchmark::State& state) {
  const auto plant = model::MakeDrillingPlant<double, 1>(model::FieldRig(), TwoSections(), {});
  using P = std::decay_t<decltype(plant)>;
  P::State x;
  DrillingState(x);
  const P::Input u{HoldingTorque(), kTopTorque, 150.0, 0.0, 0.0, model::BitContact::kOnBottom};
  sim::Rk4<P> rk4(plant.num_states());
  for (auto _ : state) {
    rk4.Step(plant, u, kDt, x);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_DrillingPlant);

PlainDrilling MakePlain() {
  const model::RigParams p = model::FieldRig();
  const model::StringCoefficients c = model::ComputeStringCoefficients(p, 100, 1, model::StringConvention::kPhysical,
                                                                       model::InertiaSplit::kEqual);
  PlainDrilling q = PlainDrilling::Make(p, 100, c.ir, c.ib, c.stiffness, c.damping);
  q.u_draw = HoldingTorque();
  q.u_top = kTopTorque;
  q.eps = 150.0;
  return q;
}

void BM_DrillingPlainLoop(benchmark::State& state) {
  const PlainDrilling q = MakePlain();
  Eigen::Matrix<double, 10, 1> x;
  DrillingState(x);
  for (auto _ : state) {
    q.Step(x.data(), kDt);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_DrillingPlainLoop);

void BM_TorsionalString(benchmark::State& state) {
  model::StringOptions o = TwoSections();
  o.elements = static_cast<int>(state.range(0));
  const auto plant = model::MakeTorsionalPlant<double>(model::FieldRig(), o, {});
  using P = std::decay_t<decltype(plant)>;
  P::State x = P::State::Zero(plant.num_states());
  for (int i = 3; i < x.size(); i += 2) x[i] = 0.63;
  x[0] = kTopTorque;
  const P::Input u{kTopTorque, 3 * 0.3048 / 60, 150.0, 0.0, model::BitContact::kOnBottom};
  sim::Rk4<P> rk4(plant.num_states());
  for (auto _ : state) {
    rk4.Step(plant, u, kDt, x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["states"] = plant.num_states();
}
BENCHMARK(BM_TorsionalString)->Arg(10)->Arg(100)->Arg(1000);

// The plain loop must compute what the model computes, or the ratio means nothing.
double PlainVersusModelDifference() {
  const auto plant = model::MakeDrillingPlant<double, 1>(model::FieldRig(), TwoSections(), {});
  using P = std::decay_t<decltype(plant)>;
  P::State x;
  DrillingState(x);
  Eigen::Matrix<double, 10, 1> y = x;
  const P::Input u{HoldingTorque(), kTopTorque, 150.0, 0.0, 0.0, model::BitContact::kOnBottom};
  const PlainDrilling q = MakePlain();
  sim::Rk4<P> rk4(10);
  for (int k = 0; k < 100000; ++k) {
    rk4.Step(plant, u, kDt, x);
    q.Step(y.data(), kDt);
  }
  return ((x - y).cwiseAbs().array() / (1.0 + x.cwiseAbs().array())).maxCoeff();
}

// State after the benchmark, to show the operating point held (printed, not asserted).
double HookDriftAfter(int steps) {
  const auto plant = model::MakeDrillingPlant<double, 1>(model::FieldRig(), TwoSections(), {});
  using P = std::decay_t<decltype(plant)>;
  P::State x;
  DrillingState(x);
  const P::Input u{HoldingTorque(), kTopTorque, 150.0, 0.0, 0.0, model::BitContact::kOnBottom};
  sim::Rk4<P> rk4(10);
  for (int k = 0; k < steps; ++k) rk4.Step(plant, u, kDt, x);
  return x[2] + 1.0;
}

}  // namespace
}  // namespace derrick::bench

int main(int argc, char** argv) {
  std::string json_path = "model_benchmark.json";
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--json" && i + 1 < argc) {
      json_path = argv[++i];
      continue;
    }
    args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  const double diff = derrick::bench::PlainVersusModelDifference();
  derrick::bench::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto& ns = reporter.ns_;
  const double model = ns["BM_DrillingPlant"], plain = ns["BM_DrillingPlainLoop"];
  nlohmann::json j;
  j["ns_per_rk4_step"] = ns;
  j["drilling_plant_over_plain_loop"] = model / plain;
  j["drilling_plant_steps_per_second"] = 1e9 / model;
  j["plain_loop_max_relative_difference_after_1s"] = diff;
  std::printf("\n(b) drilling plant / plain loop = %.3f  (target <= 1.3)\n", model / plain);
  std::printf("(b) drilling plant: %.3g RK4 steps per second on one core (target >= 5e6)\n", 1e9 / model);
  std::printf("    plain loop and model agree to %.2e (max relative state difference after 1 s)\n", diff);
  std::printf("    hook drift over 1e6 steps (10 s): %.3g m\n", derrick::bench::HookDriftAfter(1000000));
  std::ofstream(json_path) << j.dump(2) << "\n";
  std::printf("wrote %s\n", json_path.c_str());
  return 0;
}
