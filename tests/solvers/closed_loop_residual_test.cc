// The closed-loop residual of tuning (solvers/closed_loop_residual.h), the problem of `derrick
// tune`: derivatives through the whole simulation, recovery of known gains, and robust against
// nominal tuning (issue 4's tests).

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "derrick/solvers/jet_cost_function.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/thesis_tuning_tables.h"
#include "derrick/units/units.h"
#include "derrick/solvers/closed_loop_residual.h"

#include <catch2/catch.hpp>

namespace derrick::solvers {
namespace {

using loop::LoopKind;

TuningLoopSetup VerticalCpidSetup() {
  TuningLoopSetup s;
  s.kind = LoopKind::kVertical;
  s.rig.params = model::FieldRig();
  s.rig.params.actuator_wn = 1e4;  // the thesis's gains need a fast actuator (docs/controllers.md)
  s.rig.pipes = 100;
  s.controller.type = "cpid";
  s.controller.label = "CPID";
  s.controller.preset = "field_initial";
  s.torque_max = s.rig.params.drawworks_torque_max;
  return s;
}

// Hoisting at 40.5 ft/min, ramped in from 0.05 s over 0.1 s, against a 1 Hz disturbance.
TuningScenario TrippingScenario(double duration, double pipes = 100) {
  TuningScenario s;
  s.name = "trip";
  s.duration = duration;
  s.pipes = pipes;
  const double v = -40.5 * units::kFoot / 60.0;
  s.channels.Set("hook_speed_reference", sim::Signal::Table({0.0, 0.05, 0.15}, {0.0, 0.0, v}));
  s.channels.Set("vertical_disturbance", sim::Signal::Sine(2e4, 1.0, 0.0, 0.0));
  return s;
}

std::vector<double> Scales(const std::vector<solvers::BoundedParameter>& p) {
  std::vector<double> s;
  for (const auto& q : p) s.push_back(q.scale);
  return s;
}

// ‖central difference − column j of jac‖ / ‖column j‖ at z, with step h in scaled units; the
// column must not vanish (a derivative that is zero everywhere would pass any check).
double JacobianColumnError(const solvers::JetCostFunction& f, const std::vector<double>& z, int j, double h,
                           const std::vector<double>& jac) {
  const int n = static_cast<int>(z.size());
  const size_t m = jac.size() / n;
  std::vector<double> up = z, down = z, r_up(m), r_down(m);
  up[j] += h;
  down[j] -= h;
  const double* a = up.data();
  const double* b = down.data();
  REQUIRE(f.Evaluate(&a, r_up.data(), nullptr));
  REQUIRE(f.Evaluate(&b, r_down.data(), nullptr));
  double diff = 0, norm = 0;
  for (size_t i = 0; i < m; ++i) {
    const double fd = (r_up[i] - r_down[i]) / (2 * h);
    diff += std::pow(fd - jac[i * n + j], 2);
    norm += std::pow(jac[i * n + j], 2);
  }
  INFO("|J column " << j << "| = " << std::sqrt(norm));
  REQUIRE(norm > 0.0);
  return std::sqrt(diff / norm);
}

TEST_CASE("The autodiff Jacobian of the closed-loop CPID residual agrees with central differences",
          "[tune][autodiff]") {
  TuningLoopSetup setup = VerticalCpidSetup();
  const auto table = solvers::ThesisTuningTable("appendix_b", "cpid");
  for (const auto& p : table) setup.tuned.push_back(p.name);
  const TuningScenario scenario = TrippingScenario(0.3);
  const auto model = MakeTuningModel(setup, scenario);
  const int n = 8, m = model->num_residuals();
  REQUIRE(m == 3000);  // one residual per 1e-4 s controller sample
  const std::vector<double> scales = Scales(table);
  std::vector<double> z(n);
  for (int j = 0; j < n; ++j) z[j] = table[j].initial / scales[j];

  const solvers::JetCostFunction f(*model, scales, 1.0, 2);
  std::vector<double> r(m), jac(static_cast<size_t>(m) * n);
  const double* zp = z.data();
  double* jp = jac.data();
  REQUIRE(f.Evaluate(&zp, r.data(), &jp));
  for (int j = 0; j < n; ++j) {
    // Central difference with a step of 1e-6 of the gain (at least 1e-3 scale units): the gains
    // differ by eleven orders of magnitude, and a fixed step drowns the small ones in the
    // simulation's rounding. The residual is smooth there (no saturation).
    const double h = std::max(1e-3, 1e-6 * std::abs(z[j]));
    INFO("parameter " << table[j].name);
    // Truncation error O(h²) relative to the column; 1e-4 leaves room for rounding in the difference.
    CHECK(JacobianColumnError(f, z, j, h, jac) < 1e-4);
  }
}

// The bounded LM from `start` on a model whose target is the response at `truth`: converged, at the
// truth (the target is exact there, zero residual: 1e-6 relative is far below a 30 % start).
void CheckRecoversGains(const ResidualModel& model, std::vector<solvers::BoundedParameter> start,
                        const std::vector<double>& truth) {
  solvers::LeastSquaresProblem problem;
  problem.parameter_sets.push_back({"gains", std::move(start)});
  problem.blocks.push_back({"target", &model, 0, 1.0});
  solvers::LeastSquaresOptions o;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-10;
  const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, o);
  INFO(r.termination);
  CHECK(r.status == solvers::SolverStatus::kConverged);
  for (size_t i = 0; i < truth.size(); ++i) CHECK(r.parameters[0][i] == Approx(truth[i]).epsilon(1e-6));
  CHECK(r.final_cost < 1e-12 * r.initial_cost);
}

TEST_CASE("LM recovers known top-drive PI gains from a start 30 % off (model-reference target)", "[tune][lm]") {
  TuningLoopSetup setup;
  setup.kind = LoopKind::kRotational;
  setup.rig.params = model::FieldRig();
  setup.rig.pipes = 100;
  setup.ideal_actuator = true;
  setup.controller.type = "pi";
  setup.controller.label = "PI";
  setup.tuned = {"kp", "ki"};
  setup.torque_max = setup.rig.params.top_drive_torque_max;
  TuningScenario s;
  s.name = "spin_up";
  s.duration = 3.0;
  s.dt = 1e-4;
  s.sample_time = 1e-3;
  s.pipes = 100;
  s.channels.Set("rotary_speed_reference", sim::Signal::Table({0.0, 0.1, 0.6}, {0.0, 0.0, 60.0 * units::kRpm}));
  // The target is the response of the loop with the true gains, sampled at the controller's instants.
  const std::vector<double> truth = {2e4, 2e5};
  const TuningResponse reference = SimulateTuningResponse(setup, s, truth);
  s.channels.Set(kTargetChannel, sim::Signal::Table(reference.t, reference.measurement));
  const auto model = MakeTuningModel(setup, s);

  CheckRecoversGains(*model, {{"kp", 1.3 * truth[0], 1e3, 1e5, 1e3}, {"ki", 0.7 * truth[1], 1e4, 1e6, 1e4}}, truth);
}

// An identified discrete-time plant (model::SampledSpeedPlant) of 20-ms samples, y(k+1) = a·y(k) +
// b·u(k), in any scalar: the model of a sampled hoist whose speed the loop reads every 20 ms.
template <typename T>
class FirstOrderSpeedModel final : public model::SampledModel<T> {
 public:
  T Output() const override { return y_; }
  void Advance(const T& u) override { y_ = T(0.9) * y_ + T(-0.2) * u; }

 private:
  T y_ = T(0.0);
};

TuningLoopSetup SampledPlantSetup() {
  TuningLoopSetup setup;
  setup.kind = LoopKind::kVertical;
  setup.rig.params = model::PrototypeRig();
  setup.controller.type = "pi";
  setup.controller.label = "PI";
  setup.tuned = {"kp", "ki"};
  setup.torque_max = 10.0;
  setup.identified_name = "first-order model";
  setup.identified_sampled = [] { return std::make_unique<FirstOrderSpeedModel<double>>(); };
  setup.identified_sampled_jet = [] { return std::make_unique<FirstOrderSpeedModel<TuningJet>>(); };
  setup.identified_sample_time = 0.02;
  return setup;
}

TuningScenario SampledPlantStep() {
  TuningScenario s;
  s.name = "step";
  s.duration = 2.0;
  s.dt = 1e-3;
  s.sample_time = 0.02;  // the controller samples with the model
  s.channels.Set("hook_speed_reference", sim::Signal::Table({0.0, 0.1, 0.1001}, {0.0, 0.0, -0.04}));
  return s;
}

TEST_CASE("Tuning through an identified discrete-time plant: the Jacobian agrees with central differences "
          "and LM recovers known gains",
          "[tune][autodiff][sampled]") {
  TuningLoopSetup setup = SampledPlantSetup();
  TuningScenario s = SampledPlantStep();
  const std::vector<double> truth = {-0.8, -4.0};  // kp [N.m/(m/s)], ki [N.m/m]: the plant's gain is negative
  const TuningResponse reference = SimulateTuningResponse(setup, s, truth);
  REQUIRE(reference.measurement.size() == 100);
  CHECK(reference.measurement.back() == Approx(-0.04).margin(2e-3));  // the integrator settles the step
  s.channels.Set(kTargetChannel, sim::Signal::Table(reference.t, reference.measurement));
  const auto model = MakeTuningModel(setup, s);

  const std::vector<double> scales = {0.1, 1.0};
  const std::vector<double> z = {1.3 * truth[0] / scales[0], 0.7 * truth[1] / scales[1]};
  const solvers::JetCostFunction f(*model, scales, 1.0, 2);
  const int m = model->num_residuals();
  std::vector<double> r(m), jac(static_cast<size_t>(m) * 2);
  const double* zp = z.data();
  double* jp = jac.data();
  REQUIRE(f.Evaluate(&zp, r.data(), &jp));
  for (int j = 0; j < 2; ++j) CHECK(JacobianColumnError(f, z, j, 1e-6 * std::abs(z[j]), jac) < 1e-6);

  CheckRecoversGains(
      *model, {{"kp", 1.3 * truth[0], -5.0, -0.01, scales[0]}, {"ki", 0.7 * truth[1], -50.0, -0.1, scales[1]}}, truth);
}

TEST_CASE("A tuning model's memo holds the solver's start and end responses, equal to a double simulation to round-off",
          "[tune][memo]") {
  TuningLoopSetup setup = VerticalCpidSetup();
  setup.tuned = {"pi", "di"};
  const TuningScenario s = TrippingScenario(0.3);
  auto memo = std::make_shared<ResponseMemo>();
  const auto model = MakeTuningModel(setup, s, memo);
  solvers::LeastSquaresProblem problem;
  problem.parameter_sets.push_back({"gains", {{"pi", 200, 20, 400, 1}, {"di", 0.0, -0.1, 0.05, 0.01}}});
  problem.blocks.push_back({s.name, model.get(), 0, 1.0});
  solvers::LeastSquaresOptions o;
  o.max_iterations = 8;
  const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, o);
  REQUIRE(r.iterations > 0);
  for (const std::vector<double>& gains : {std::vector<double>{200, 0.0}, r.parameters[0]}) {
    const std::optional<TuningResponse> kept = memo->Find(gains);
    REQUIRE(kept.has_value());
    const TuningResponse direct = SimulateTuningResponse(setup, s, gains);
    CHECK(kept->t == direct.t);
    REQUIRE(kept->measurement.size() == direct.measurement.size());
    // The Jet pass's values are the same arithmetic as the double simulation, compiled apart: the
    // compiler may fuse a multiply-add in one and not the other, so they agree to round-off, not
    // to the bit. 1e-9 of the signal's range is a million times that round-off and far below any
    // difference a plot or a metric could show.
    auto range = [](const std::vector<double>& v) {
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      return *hi - *lo;
    };
    double dy = 0, du = 0;
    for (size_t k = 0; k < direct.measurement.size(); ++k) {
      dy = std::max(dy, std::abs(kept->measurement[k] - direct.measurement[k]));
      du = std::max(du, std::abs(kept->command[k] - direct.command[k]));
    }
    INFO("max |dy| " << dy << " of range " << range(direct.measurement) << ", max |du| " << du);
    CHECK(dy <= 1e-9 * range(direct.measurement));
    CHECK(du <= 1e-9 * range(direct.command));
    CHECK(kept->performance.ise == Approx(direct.performance.ise).epsilon(1e-9));
  }
  // Values never evaluated are not invented.
  CHECK_FALSE(memo->Find({201, 0.0}).has_value());
}

TEST_CASE("Robust tuning gives a lower worst-case ISE over the operating points than nominal tuning",
          "[tune][robust]") {
  TuningLoopSetup setup = VerticalCpidSetup();
  // The inner loop's gains, with room to move (the Appendix B bounds are ±0.02 %), from a start that
  // is stable at every operating point (Appendix B's Pi = 107 limit-cycles with an empty hook).
  setup.tuned = {"pi", "di"};
  const std::vector<solvers::BoundedParameter> params = {{"pi", 200, 20, 400, 1}, {"di", 0.0, -0.1, 0.05, 0.01}};
  std::vector<TuningScenario> envelope;
  for (double pipes : {0.0, 300.0}) {
    for (double mass : {0.8, 1.2}) {
      TuningScenario s = TrippingScenario(0.4, pipes);
      s.mass_factor = mass;
      s.name = "p" + std::to_string(static_cast<int>(pipes)) + "_m" + std::to_string(mass);
      envelope.push_back(s);
    }
  }
  std::vector<std::unique_ptr<solvers::ResidualModel>> models;
  for (const auto& s : envelope) models.push_back(MakeTuningModel(setup, s));
  const auto nominal_model = MakeTuningModel(setup, TrippingScenario(0.4, 100));

  solvers::LeastSquaresProblem nominal, robust;
  nominal.parameter_sets.push_back({"gains", params});
  nominal.blocks.push_back({"nominal", nominal_model.get(), 0, 1.0});
  robust.parameter_sets.push_back({"gains", params});
  for (size_t i = 0; i < envelope.size(); ++i) robust.blocks.push_back({envelope[i].name, models[i].get(), 0, 1.0});
  solvers::LeastSquaresOptions o;
  o.threads = 2;
  const auto rn = solvers::SolveLeastSquares(nominal, o);
  const auto rr = solvers::SolveLeastSquares(robust, o);

  // Worst case over the envelope, each evaluated by a separate double simulation.
  auto worst = [&](const std::vector<double>& gains) {
    double w = 0;
    for (const auto& s : envelope) w = std::max(w, SimulateTuningResponse(setup, s, gains).performance.ise);
    return w;
  };
  const double worst_nominal = worst(rn.parameters[0]);
  const double worst_robust = worst(rr.parameters[0]);
  INFO("nominal gains " << rn.parameters[0][0] << ", " << rn.parameters[0][1] << " worst ISE " << worst_nominal);
  INFO("nominal: " << rn.termination << "; robust: " << rr.termination << " after " << rr.iterations);
  INFO("robust gains " << rr.parameters[0][0] << ", " << rr.parameters[0][1] << " worst ISE " << worst_robust);
  CHECK(worst_robust < worst_nominal);
  CHECK(worst_robust < worst({200, 0.0}));
}

TEST_CASE("A tuning evaluation that runs the rig beyond its envelope fails, so the step is rejected",
          "[tune][envelope]") {
  // Issue 13, item 14: a gain set whose response the rig could not follow is no candidate.
  TuningLoopSetup setup = VerticalCpidSetup();
  setup.tuned = {"pi"};
  const TuningScenario s = TrippingScenario(0.3);  // hoists at 40.5 ft/min = 0.206 m/s
  const double pi = 200;
  std::vector<double> r;
  {
    const auto model = MakeTuningModel(setup, s);
    r.resize(model->num_residuals());
    CHECK(model->Evaluate(&pi, r.data()));
  }
  // The same loop on a rig whose drawworks is rated for 0.05 m/s: 0.206 m/s is beyond twice that.
  setup.rig.params.max_hook_speed = 0.05;
  const auto model = MakeTuningModel(setup, s);
  CHECK_FALSE(model->Evaluate(&pi, r.data()));
  CHECK_THROWS_WITH(SimulateTuningResponse(setup, s, {pi}), Catch::Contains("beyond the rig's maximum"));
}

TEST_CASE("Tuning scenarios reject what they cannot simulate", "[tune][errors]") {
  TuningLoopSetup setup = VerticalCpidSetup();
  setup.tuned = {"pi"};
  TuningScenario s = TrippingScenario(0.2);
  s.sample_time = 1.5e-5;  // not a multiple of dt = 1e-5
  CHECK_THROWS_AS(MakeTuningModel(setup, s), InputError);
  s = TrippingScenario(0.2);
  s.analysis_from = 0.3;
  CHECK_THROWS_AS(MakeTuningModel(setup, s), InputError);
  setup.kind = LoopKind::kRotational;
  s = TrippingScenario(0.2);
  s.mass_factor = 1.2;
  CHECK_THROWS_AS(MakeTuningModel(setup, s), InputError);
}

}  // namespace
}  // namespace derrick::solvers
