// Step-response requirement tuning (thesis 5.2 and 10.4.3): each method tunes a PID speed loop from
// gains with 23 % overshoot until it meets the prototype's requirements of Table 10.2, judged by
// an independent simulation here, not by the tuner's own report.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/solvers/requirement_tuner.h"

namespace derrick::solvers {
namespace {

// A speed loop: actuator lag τa, first-order mechanics τm, gain K, under a PID on the error with a
// first-order derivative filter Tf, all states integrated together by fixed-step RK4 at h:
//   ȧ = (K·u − a)/τa,  v̇ = (a − v)/τm,  ξ̇ = e,  ẇ = (e − w)/Tf,  u = Kp·e + Ki·ξ + Kd·(e − w)/Tf,
// e = target − v. Returns v_k at t_k = k·h. p = [Kp, Ki, Kd], and optionally [.., b, Tf] with a
// set-point weight b on the proportional term (u's first term becomes Kp·(b·target − v)).
// Templated on the scalar, so the tuners can differentiate it (DESIGN.md §3).
struct SpeedLoopStep {
  double target = 1.0;
  double gain = 1.0, tau_a = 0.05, tau_m = 0.3, tf = 0.01;
  double h = 0.002;
  int samples = 501;  // 1 s

  template <typename T>
  bool operator()(const T* p, T* y) const {
    const T& kp = p[0];
    const T& ki = p[1];
    const T& kd = p[2];
    const T b = extended ? p[3] : T(1.0);
    const T filter = extended ? p[4] : T(tf);
    const T r(target);
    auto derivatives = [&](const T* x, T* dx) {
      const T e = r - x[1];
      const T de = (e - x[3]) / filter;
      const T u = kp * (b * r - x[1]) + ki * x[2] + kd * de;
      dx[0] = (T(gain) * u - x[0]) / T(tau_a);
      dx[1] = (x[0] - x[1]) / T(tau_m);
      dx[2] = e;
      dx[3] = de;
    };
    T x[4] = {T(0.0), T(0.0), T(0.0), T(0.0)};  // at rest before the step, w = 0: the derivative kicks
    y[0] = x[1];
    for (int k = 1; k < samples; ++k) {
      T k1[4], k2[4], k3[4], k4[4], s[4];
      derivatives(x, k1);
      for (int i = 0; i < 4; ++i) s[i] = x[i] + T(0.5 * h) * k1[i];
      derivatives(s, k2);
      for (int i = 0; i < 4; ++i) s[i] = x[i] + T(0.5 * h) * k2[i];
      derivatives(s, k3);
      for (int i = 0; i < 4; ++i) s[i] = x[i] + T(h) * k3[i];
      derivatives(s, k4);
      for (int i = 0; i < 4; ++i) x[i] += T(h / 6.0) * (k1[i] + T(2.0) * k2[i] + T(2.0) * k3[i] + k4[i]);
      y[k] = x[1];
      if (!(std::abs(ValueOf(x[1])) < 100.0 * std::abs(target))) return false;  // diverged
    }
    return true;
  }

  bool extended = false;
};

// The same loop, but the simulation "fails" (as a diverging one would) for Kd above a limit,
// where the unconstrained optimum lies.
struct FailingAboveKd {
  SpeedLoopStep loop;
  double kd_limit;
  template <typename T>
  bool operator()(const T* p, T* y) const {
    if (ValueOf(p[2]) > kd_limit) return false;
    return loop(p, y);
  }
};

struct NeverSimulates {
  template <typename T>
  bool operator()(const T*, T*) const {
    return false;
  }
};

// Table 10.2, the prototype's vertical motion: rise < 0.15 s, settling < 0.3 s, overshoot < 1 %.
StepRequirements Prototype() {
  StepRequirements r;
  r.rise_time = 0.15;
  r.settling_time = 0.3;
  r.overshoot = 0.01;
  return r;
}

// Kp = 3, Ki = 20, Kd = 0 overshoots by 23 %. The gain bounds keep the optimum where all three
// requirements are (nearly) active, so none of them is met for free.
std::vector<BoundedParameter> Gains() {
  return {{"kp", 3.0, 0.0, 6.0, 1.0}, {"ki", 20.0, 0.0, 40.0, 5.0}, {"kd", 0.0, 0.0, 0.5, 0.1}};
}

RequirementProblem Problem(const ResidualModel& response, const SpeedLoopStep& loop) {
  RequirementProblem problem;
  problem.parameters = Gains();
  problem.response = &response;
  problem.sample_time = loop.h;
  problem.target = loop.target;
  problem.requirements = Prototype();
  return problem;
}

// The independent judge: simulate the loop in double at p and read it with ComputeStepInfo.
StepInfo Simulate(const SpeedLoopStep& loop, const std::vector<double>& p) {
  std::vector<double> t(loop.samples), y(loop.samples);
  for (int k = 0; k < loop.samples; ++k) t[k] = k * loop.h;
  REQUIRE(loop(p.data(), y.data()));
  return ComputeStepInfo(t, y, loop.target);
}

void CheckWithinBounds(const std::vector<BoundedParameter>& gains, const std::vector<double>& p) {
  REQUIRE(p.size() == gains.size());
  for (size_t j = 0; j < p.size(); ++j) {
    INFO(gains[j].name << " = " << p[j]);
    CHECK(p[j] >= gains[j].lower);
    CHECK(p[j] <= gains[j].upper);
  }
}

RequirementOptions Options(RequirementMethod method) {
  RequirementOptions options;
  options.method = method;
  options.max_evaluations = 400;
  // Stopped by the evaluation count alone: a time limit would make the results depend on the
  // machine (a sanitizer build runs several times slower).
  options.max_seconds = 3600.0;
  return options;
}

TEST_CASE("every method tunes a PID from 23 % overshoot to meet Table 10.2's requirements",
          "[solvers][requirement_tuner]") {
  const RequirementMethod method =
      GENERATE(RequirementMethod::kCobyla, RequirementMethod::kBobyqa, RequirementMethod::kIsres,
               RequirementMethod::kCrs2Local, RequirementMethod::kIpoptEnvelope);
  INFO("method " << ToString(method));
  const SpeedLoopStep loop;
  const ResidualModelOf<SpeedLoopStep> response(loop, 3, loop.samples);
  const RequirementProblem problem = Problem(response, loop);

  const StepInfo start = Simulate(loop, InitialValues(problem.parameters));
  REQUIRE(start.overshoot > 0.2);  // the start violates the overshoot requirement by 20×

  int reported = 0, last_evaluation = 0;
  bool sane = true;
  RequirementOptions options = Options(method);
  options.on_evaluation = [&](int evaluation, double objective, double worst) {
    sane = sane && evaluation >= last_evaluation && std::isfinite(objective) && worst >= 0.0;
    last_evaluation = evaluation;
    ++reported;
  };
  const RequirementResult result = SolveRequirements(problem, options);
  INFO(result.OneLine());

  const StepInfo tuned = Simulate(loop, result.parameters);
  CHECK(tuned.rise_time <= 0.15);
  CHECK(tuned.settling_time <= 0.3);
  CHECK(tuned.overshoot <= 0.01);
  CheckWithinBounds(problem.parameters, result.parameters);

  CHECK(result.met);
  // Met: the status is how the optimiser ended, never "infeasible" or "failed".
  CHECK(result.status != SolverStatus::kInfeasible);
  CHECK(result.status != SolverStatus::kFailed);
  REQUIRE(result.checks.size() == 3);
  for (const RequirementCheck& c : result.checks) CHECK(c.met);
  // The report is a fresh simulation at the returned parameters: it equals the judge's.
  CHECK(result.final.rise_time == Approx(tuned.rise_time).margin(1e-12));
  CHECK(result.final.settling_time == Approx(tuned.settling_time).margin(1e-12));
  CHECK(result.final.overshoot == Approx(tuned.overshoot).margin(1e-12));
  CHECK(result.initial.overshoot == Approx(start.overshoot).margin(1e-12));
  CHECK(result.final_cost < result.initial_cost);
  CHECK(reported > 0);
  CHECK(sane);  // counts never go back, objectives are finite, violations ≥ 0
  // The budget: the start, the optimiser's share, and the final report; Ipopt may overrun by one
  // iteration's line search (a 3-parameter gradient is one Jet pass).
  CHECK(result.evaluations > 1);
  if (method == RequirementMethod::kIpoptEnvelope) {
    CHECK(result.status == SolverStatus::kConverged);  // Ipopt's KKT error below its tol
    CHECK(result.optimality <= result.optimality_tolerance);
  } else {
    CHECK(result.evaluations <= options.max_evaluations + 1);
  }
}

TEST_CASE("the global methods are repeatable with a seed", "[solvers][requirement_tuner]") {
  const RequirementMethod method = GENERATE(RequirementMethod::kIsres, RequirementMethod::kCrs2Local);
  INFO("method " << ToString(method));
  const SpeedLoopStep loop;
  const ResidualModelOf<SpeedLoopStep> response(loop, 3, loop.samples);
  const RequirementProblem problem = Problem(response, loop);
  RequirementOptions options = Options(method);
  options.max_evaluations = 200;
  options.seed = 7;
  const RequirementResult a = SolveRequirements(problem, options);
  const RequirementResult b = SolveRequirements(problem, options);
  CHECK(a.parameters == b.parameters);
  CHECK(a.evaluations == b.evaluations);
}

TEST_CASE("a negative step is tuned as the mirrored positive one", "[solvers][requirement_tuner]") {
  const RequirementMethod method = GENERATE(RequirementMethod::kCobyla, RequirementMethod::kIpoptEnvelope);
  INFO("method " << ToString(method));
  SpeedLoopStep loop;
  loop.target = -2.0;
  const ResidualModelOf<SpeedLoopStep> response(loop, 3, loop.samples);
  const RequirementResult result = SolveRequirements(Problem(response, loop), Options(method));
  INFO(result.OneLine());
  const StepInfo tuned = Simulate(loop, result.parameters);
  CHECK(tuned.rise_time <= 0.15);
  CHECK(tuned.settling_time <= 0.3);
  CHECK(tuned.overshoot <= 0.01);
  CHECK(tuned.peak < 0.0);
  CHECK(result.met);
}

TEST_CASE("simulations that fail in part of the box count as bad points, not as errors",
          "[solvers][requirement_tuner]") {
  const RequirementMethod method =
      GENERATE(RequirementMethod::kCobyla, RequirementMethod::kBobyqa, RequirementMethod::kIpoptEnvelope);
  INFO("method " << ToString(method));
  const SpeedLoopStep loop;
  // Without the failures the optimum has Kd ≈ 0.43; with them it must stay at Kd ≤ 0.35.
  const ResidualModelOf<FailingAboveKd> response(FailingAboveKd{loop, 0.35}, 3, loop.samples);
  RequirementProblem problem = Problem(response, loop);
  const RequirementResult result = SolveRequirements(problem, Options(method));
  INFO(result.OneLine());
  CHECK(result.parameters[2] <= 0.35);
  CheckWithinBounds(problem.parameters, result.parameters);
  const StepInfo tuned = Simulate(loop, result.parameters);
  CHECK(tuned.rise_time <= 0.15);
  CHECK(tuned.settling_time <= 0.3);
  CHECK(tuned.overshoot <= 0.01);
  CHECK(result.met);
}

TEST_CASE("a response that never simulates gives a failed result, not a crash", "[solvers][requirement_tuner]") {
  const RequirementMethod method =
      GENERATE(RequirementMethod::kCobyla, RequirementMethod::kBobyqa, RequirementMethod::kIsres,
               RequirementMethod::kCrs2Local, RequirementMethod::kIpoptEnvelope);
  INFO("method " << ToString(method));
  const ResidualModelOf<NeverSimulates> response(NeverSimulates{}, 3, 501);
  RequirementProblem problem;
  problem.parameters = Gains();
  problem.response = &response;
  problem.sample_time = 0.002;
  problem.target = 1.0;
  problem.requirements = Prototype();
  RequirementResult result;
  REQUIRE_NOTHROW(result = SolveRequirements(problem, Options(method)));
  CHECK_FALSE(result.met);
  CHECK(result.status == SolverStatus::kFailed);
  CHECK(result.parameters == InitialValues(problem.parameters));
  CHECK(std::isnan(result.final_cost));
  CHECK(result.checks.empty());
}

TEST_CASE("requirements no gain in the box can meet end as infeasible, with the failing check named",
          "[solvers][requirement_tuner]") {
  const RequirementMethod method = GENERATE(RequirementMethod::kCobyla, RequirementMethod::kIpoptEnvelope);
  INFO("method " << ToString(method));
  const SpeedLoopStep loop;
  const ResidualModelOf<SpeedLoopStep> response(loop, 3, loop.samples);
  RequirementProblem problem = Problem(response, loop);
  // A 10-90 % rise in 5 ms is out of reach: through the two lags the speed after t is at most
  // K·u·t²/(2·τa·τm) = 8.3e-4·u at 5 ms, so 0.9 needs u ≈ 1100 for the whole 5 ms, while the largest
  // command in the box, the derivative kick Kd/Tf plus Kp, is 50 + 6.
  problem.requirements.rise_time = 0.005;
  RequirementOptions options = Options(method);
  options.max_evaluations = 100;
  const RequirementResult result = SolveRequirements(problem, options);
  INFO(result.OneLine());
  CHECK_FALSE(result.met);
  CHECK(result.status == SolverStatus::kInfeasible);
  REQUIRE_FALSE(result.checks.empty());
  CHECK(result.checks[0].name == "rise_time_s");
  CHECK_FALSE(result.checks[0].met);
  CHECK(std::isfinite(result.final_cost));
}

TEST_CASE("five parameters take two Jet passes for Ipopt's gradients", "[solvers][requirement_tuner]") {
  SpeedLoopStep loop;
  loop.extended = true;
  const ResidualModelOf<SpeedLoopStep> response(loop, 5, loop.samples);
  RequirementProblem problem = Problem(response, loop);
  problem.parameters.push_back({"b", 1.0, 0.2, 1.0, 0.1});
  problem.parameters.push_back({"tf", 0.01, 0.005, 0.05, 0.005});
  RequirementOptions options = Options(RequirementMethod::kIpoptEnvelope);
  options.threads = 2;
  const RequirementResult result = SolveRequirements(problem, options);
  INFO(result.OneLine());
  CheckWithinBounds(problem.parameters, result.parameters);
  std::vector<double> y(loop.samples), t(loop.samples);
  for (int k = 0; k < loop.samples; ++k) t[k] = k * loop.h;
  REQUIRE(loop(result.parameters.data(), y.data()));
  const StepInfo tuned = ComputeStepInfo(t, y, loop.target);
  CHECK(tuned.rise_time <= 0.15);
  CHECK(tuned.settling_time <= 0.3);
  CHECK(tuned.overshoot <= 0.01);
  CHECK(result.met);
  CHECK(result.status == SolverStatus::kConverged);
}

TEST_CASE("malformed requirement problems throw InputError", "[solvers][requirement_tuner][errors]") {
  const SpeedLoopStep loop;
  const ResidualModelOf<SpeedLoopStep> response(loop, 3, loop.samples);
  const RequirementOptions options = Options(RequirementMethod::kCobyla);
  auto fails = [&](auto change, const RequirementOptions& o) {
    RequirementProblem problem = Problem(response, loop);
    change(problem);
    CHECK_THROWS_AS(SolveRequirements(problem, o), InputError);
  };
  fails([](RequirementProblem& p) { p.response = nullptr; }, options);
  fails([](RequirementProblem& p) { p.parameters.pop_back(); }, options);
  fails([](RequirementProblem& p) { p.parameters[0].initial = 7.0; }, options);  // outside [0, 6]
  fails([](RequirementProblem& p) { p.target = 0.0; }, options);
  fails([](RequirementProblem& p) { p.sample_time = 0.0; }, options);
  fails([](RequirementProblem& p) { p.step_time = 1.0; }, options);  // 1 sample after it
  fails([](RequirementProblem& p) { p.requirements = StepRequirements{}; }, options);  // nothing to meet
  fails([](RequirementProblem& p) { p.requirements.overshoot = 0.0; }, options);
  fails([](RequirementProblem& p) { p.parameters[1].upper = 1e300; }, Options(RequirementMethod::kIsres));
  fails([](RequirementProblem& p) { p.parameters[1].lower = -1e300; }, Options(RequirementMethod::kCrs2Local));
  RequirementOptions zero_budget = options;
  zero_budget.max_evaluations = 0;
  fails([](RequirementProblem&) {}, zero_budget);
}

TEST_CASE("requirement methods parse from and print to their names", "[solvers][requirement_tuner]") {
  for (const char* name : {"cobyla", "bobyqa", "isres", "crs2", "ipopt"}) {
    CHECK(ToString(ParseRequirementMethod(name)) == name);
  }
  CHECK(ParseRequirementMethod("crs2") == RequirementMethod::kCrs2Local);
  CHECK(ParseRequirementMethod("ipopt") == RequirementMethod::kIpoptEnvelope);
  CHECK_THROWS_AS(ParseRequirementMethod("COBYLA"), InputError);
  CHECK_THROWS_AS(ParseRequirementMethod("simplex"), InputError);
}

}  // namespace
}  // namespace derrick::solvers
