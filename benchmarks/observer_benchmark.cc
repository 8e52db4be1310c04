// Benchmark of issue 6: per observer order (2n + 2 = 4 … 200) on the field string (100 pipes,
// physical convention), the synthesis time of each gain method and the cost of one observer step.
//
// Run: build/release/benchmarks/observer_benchmark [--json observer_benchmark.json]
// It prints a table and writes JSON; it asserts nothing (DESIGN.md §7).

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/estimators/luenberger_observer.h"
#include "derrick/estimators/observer_gains.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_string.h"

namespace {

namespace est = derrick::estimators;
namespace model = derrick::model;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

est::ObserverModel FieldString(int elements) {
  const model::RigParams p = model::FieldRig();
  const model::StringCoefficients s = model::ComputeStringCoefficients(p, 100.0, elements, model::StringConvention::kPhysical,
                                                                       model::InertiaSplit::kEqual);
  return est::MakeObserverModel(model::MakeTorsionalParams<double>(s, p), elements);
}

// The best of `repeats` runs of f, in seconds.
template <class F>
double Best(int repeats, F f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t = Clock::now();
    f();
    best = std::min(best, Seconds(t));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--json") json_path = argv[i + 1];
  }
  nlohmann::json rows = nlohmann::json::array();
  std::printf("%6s %12s %12s %12s %14s %12s %12s\n", "order", "thesis [s]", "place [s]", "kalman [s]", "cond(X)",
              "step [ns]", "ns/state");
  for (int elements : {1, 3, 9, 24, 49, 99, 149}) {
    const est::ObserverModel m = FieldString(elements);
    const int ns = m.num_states();
    Eigen::MatrixXd l_thesis, l_place;
    est::KalmanGain kalman;
    double condition = 0.0;
    const int repeats = ns <= 50 ? 5 : 1;
    const double t_thesis = Best(repeats, [&] { l_thesis = est::ThesisBinomialGain(ns, 2.3, 1.0); });
    const Eigen::VectorXcd poles = est::ShiftedPoles(m, 2.0);
    const double t_place = Best(repeats, [&] {
      const est::PolePlacement p = est::PlaceObserverPoles(m, poles);
      l_place = p.gain;
      condition = p.condition;
    });
    const Eigen::Matrix2d r = Eigen::Vector2d(1e-6, 1e-4).asDiagonal();
    const Eigen::MatrixXd q = est::TorqueProcessNoise(m, 1e6, 1e-8);
    const double t_kalman = Best(repeats, [&] { kalman = est::SteadyStateKalmanGain(m, q, r); });
    // Step cost: the Kalman observer, 1e-4 s steps (the cost does not depend on the gain's values).
    est::LuenbergerObserver obs(m, kalman.gain, Eigen::VectorXd::Zero(ns));
    const int steps = 200000 / ns + 1000;
    const double t_step = Best(3, [&] {
      for (int k = 0; k < steps; ++k) obs.Step(1e-4, 1e4, 0.01 * k * 1e-4, 0.01);
    });
    const double ns_per_step = 1e9 * t_step / steps;
    std::printf("%6d %12.3e %12.3e %12.3e %14.3e %12.1f %12.2f\n", ns, t_thesis, t_place, t_kalman, condition,
                ns_per_step, ns_per_step / ns);
    rows.push_back({{"order", ns},
                    {"synthesis_s", {{"thesis_binomial", t_thesis}, {"pole_placement", t_place}, {"kalman", t_kalman}}},
                    {"placement_condition", condition},
                    {"kalman_riccati_residual", kalman.residual},
                    {"observer_step_ns", ns_per_step},
                    {"estimate_check", obs.bit_speed()}});
  }
  if (!json_path.empty()) std::ofstream(json_path) << nlohmann::json{{"observer_orders", rows}}.dump(2) << "\n";
  return 0;
}
