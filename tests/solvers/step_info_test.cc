// Step-response characteristics (thesis 5.2, 10.4.3) against analytic step responses.

#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/solvers/step_info.h"

namespace derrick::solvers {
namespace {

// The unit step response of ωn²/(s² + 2ζωn·s + ωn²), 0 < ζ < 1.
double SecondOrderStep(double t, double zeta, double wn) {
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double wd = wn * root;
  return 1.0 - std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / root * std::sin(wd * t));
}

struct Record {
  std::vector<double> t, y;
};

template <class F>
Record Sample(F f, double h, double duration, double step_time = 0.0) {
  Record r;
  const int n = static_cast<int>(std::lround(duration / h)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    r.t.push_back(t);
    r.y.push_back(t < step_time ? 0.0 : f(t - step_time));
  }
  return r;
}

TEST_CASE("second-order step: overshoot exp(-pi zeta/sqrt(1-zeta^2)) and the exact 2 % settling time",
          "[solvers][step_info]") {
  const double zeta = GENERATE(0.3, 0.5, 0.7);
  const double wn = 10.0, h = 1e-3, duration = 5.0;
  auto f = [&](double t) { return SecondOrderStep(t, zeta, wn); };
  const Record r = Sample(f, h, duration);
  const StepInfo info = ComputeStepInfo(r.t, r.y, 1.0);
  INFO("zeta = " << zeta);

  // The sampled maximum misses the true peak (at t = π/ωd, where y' = 0) by at most
  // ½·|y''|·(h/2)² ≤ ½·ωn²·(h/2)² = 1.25e-5.
  const double overshoot = std::exp(-M_PI * zeta / std::sqrt(1.0 - zeta * zeta));
  if (zeta == 0.5) CHECK(overshoot == Approx(0.163).margin(5e-4));  // the textbook 16.3 %
  CHECK(info.overshoot == Approx(overshoot).margin(1.25e-5));
  CHECK(info.peak == Approx(1.0 + overshoot).margin(1.25e-5));

  // The last time |y − 1| > 0.02, found independently on a grid 1000× finer than the record (exact
  // to 1e-6). Within two record steps whatever the method; and because ComputeStepInfo
  // interpolates the crossing linearly, within h²·|y''|/(8·|y'|) + 1e-6 < 1e-5 for these ζ, whose
  // last exit is on a flank of the oscillation (|y'| ≥ 0.1 s⁻¹, |y''| ≤ 4 s⁻² there).
  double last_outside = 0.0;
  const double fine = 1e-6;
  for (long k = 0; k * fine <= duration; ++k) {
    if (std::abs(f(k * fine) - 1.0) > 0.02) last_outside = k * fine;
  }
  REQUIRE(last_outside > 0.1);
  CHECK(info.settling_time == Approx(last_outside).margin(2 * h));
  CHECK(info.settling_time == Approx(last_outside).margin(1e-5));

  // Long after settling (e^{−ζωn·4.75} ≤ 7e-7 for ζ ≥ 0.3) the tail mean is the target.
  CHECK(info.final_value == Approx(1.0).margin(1e-6));
  CHECK(info.steady_state_error < 1e-6);
}

TEST_CASE("first-order step: rise time ln(9)·tau and settling time ln(50)·tau", "[solvers][step_info]") {
  const double tau = 0.2, h = 1e-3;
  const Record r = Sample([&](double t) { return 1.0 - std::exp(-t / tau); }, h, 3.0);
  const StepInfo info = ComputeStepInfo(r.t, r.y, 1.0);
  // Linear interpolation of e^{−t/τ} between samples errs by ≤ h²/(8τ) = 6.25e-7 in time.
  CHECK(info.rise_time == Approx(std::log(9.0) * tau).margin(1e-6));
  CHECK(info.settling_time == Approx(std::log(50.0) * tau).margin(1e-6));
  CHECK(info.overshoot == 0.0);
  CHECK(info.peak == Approx(1.0 - std::exp(-3.0 / tau)).margin(1e-12));
  // The tail mean over t ∈ [2.85, 3] of e^{−t/τ} is below e^{−14.25} ≈ 6.5e-7.
  CHECK(info.steady_state_error < 1e-6);
}

TEST_CASE("a step at step_time is measured from it, and a negative step mirrors a positive one",
          "[solvers][step_info]") {
  const double h = 1e-3, step_time = 0.5;
  auto f = [](double t) { return SecondOrderStep(t, 0.5, 10.0); };
  const Record at_zero = Sample(f, h, 4.0);
  const Record delayed = Sample(f, h, 4.5, step_time);
  const StepInfo a = ComputeStepInfo(at_zero.t, at_zero.y, 1.0);
  const StepInfo b = ComputeStepInfo(delayed.t, delayed.y, 1.0, step_time);
  // The same samples shifted by exactly 500 steps: only rounding of t differs.
  CHECK(b.rise_time == Approx(a.rise_time).margin(1e-9));
  CHECK(b.settling_time == Approx(a.settling_time).margin(1e-9));
  CHECK(b.overshoot == Approx(a.overshoot).margin(1e-12));

  Record negative = at_zero;
  for (double& v : negative.y) v *= -3.0;
  const StepInfo c = ComputeStepInfo(negative.t, negative.y, -3.0);
  CHECK(c.rise_time == Approx(a.rise_time).margin(1e-9));
  CHECK(c.settling_time == Approx(a.settling_time).margin(1e-9));
  CHECK(c.overshoot == Approx(a.overshoot).margin(1e-12));
  CHECK(c.peak == Approx(-3.0 * a.peak).margin(1e-12));
  CHECK(c.final_value == Approx(-3.0 * a.final_value).margin(1e-12));
}

TEST_CASE("responses that never rise or never settle have infinite times, one always inside settles at 0",
          "[solvers][step_info]") {
  const std::vector<double> t = {0.0, 0.1, 0.2, 0.3, 0.4};
  // Reaches 80 % only.
  const StepInfo slow = ComputeStepInfo(t, {0.0, 0.3, 0.6, 0.8, 0.8}, 1.0);
  CHECK(std::isinf(slow.rise_time));
  CHECK(std::isinf(slow.settling_time));
  CHECK(slow.steady_state_error == Approx(0.2));
  // Inside the 2 % band from the start: settled at once, and already past both rise levels.
  const StepInfo there = ComputeStepInfo(t, {1.0, 1.01, 0.99, 1.0, 1.0}, 1.0);
  CHECK(there.settling_time == 0.0);
  CHECK(there.rise_time == 0.0);
  CHECK(there.overshoot == Approx(0.01));
  // Crossings interpolated between samples: 0.1 at t = 0.02 (on 0 → 0.5), 0.9 at t = 0.15 (on
  // 0.5 → 1.3); the last exit of the band at 1.02 on 1.3 → 1.0, t = 0.2 + 0.28/0.3·0.1.
  const StepInfo ramp = ComputeStepInfo(t, {0.0, 0.5, 1.3, 1.0, 1.0}, 1.0);
  CHECK(ramp.rise_time == Approx(0.13).margin(1e-12));
  CHECK(ramp.settling_time == Approx(0.2 + 0.28 / 0.3 * 0.1).margin(1e-12));
  CHECK(ramp.overshoot == Approx(0.3));
}

TEST_CASE("ComputeStepInfo refuses malformed records", "[solvers][step_info][errors]") {
  const std::vector<double> t = {0.0, 0.1, 0.2}, y = {0.0, 0.5, 1.0};
  CHECK_THROWS_AS(ComputeStepInfo(t, {0.0, 1.0}, 1.0), InputError);                      // size mismatch
  CHECK_THROWS_AS(ComputeStepInfo({0.0, 0.1}, {0.0, 1.0}, 1.0), InputError);              // < 3 samples
  CHECK_THROWS_AS(ComputeStepInfo(t, y, 0.0), InputError);                                // target 0
  CHECK_THROWS_AS(ComputeStepInfo(t, {0.0, NAN, 1.0}, 1.0), InputError);                  // non-finite y
  CHECK_THROWS_AS(ComputeStepInfo({0.0, INFINITY, 0.2}, y, 1.0), InputError);             // non-finite t
  CHECK_THROWS_AS(ComputeStepInfo(t, y, INFINITY), InputError);                           // non-finite target
  CHECK_THROWS_AS(ComputeStepInfo({0.0, 0.2, 0.1}, y, 1.0), InputError);                  // time not increasing
  CHECK_THROWS_AS(ComputeStepInfo(t, y, 1.0, 0.15), InputError);                          // 1 sample after the step
  CHECK_THROWS_AS(ComputeStepInfo(t, y, 1.0, 0.0, 0.0), InputError);                      // band 0
  CHECK_THROWS_AS(ComputeStepInfo(t, y, 1.0, 0.0, 1.0), InputError);                      // band 1
}

TEST_CASE("CheckRequirements checks the finite bounds only, by name", "[solvers][step_info]") {
  StepInfo info;
  info.rise_time = 0.12;
  info.settling_time = 0.35;
  info.overshoot = 0.004;
  info.steady_state_error = 0.0;
  // Table 10.2, the prototype's vertical motion: rise < 0.15 s, settling < 0.3 s, overshoot < 1 %.
  StepRequirements prototype;
  prototype.rise_time = 0.15;
  prototype.settling_time = 0.3;
  prototype.overshoot = 0.01;
  const std::vector<RequirementCheck> checks = CheckRequirements(info, prototype);
  REQUIRE(checks.size() == 3);
  CHECK(checks[0].name == "rise_time_s");
  CHECK(checks[0].met);
  CHECK(checks[1].name == "settling_time_s");
  CHECK_FALSE(checks[1].met);
  CHECK(checks[1].value == 0.35);
  CHECK(checks[1].bound == 0.3);
  CHECK(checks[2].name == "overshoot_fraction");
  CHECK(checks[2].met);

  StepRequirements sse;
  sse.steady_state_error = 0.001;
  info.steady_state_error = 0.001;  // at the bound: met
  const std::vector<RequirementCheck> one = CheckRequirements(info, sse);
  REQUIRE(one.size() == 1);
  CHECK(one[0].name == "steady_state_error_fraction");
  CHECK(one[0].met);

  info.rise_time = INFINITY;
  CHECK_FALSE(CheckRequirements(info, prototype)[0].met);

  StepRequirements bad;
  bad.overshoot = 0.0;
  CHECK_THROWS_AS(CheckRequirements(info, bad), InputError);
  bad.overshoot = NAN;
  CHECK_THROWS_AS(CheckRequirements(info, bad), InputError);
  bad = StepRequirements{};
  bad.band = 0.0;
  CHECK_THROWS_AS(CheckRequirements(info, bad), InputError);
  // A percentage read as a fraction: no response meets it.
  bad = StepRequirements{};
  bad.overshoot = 5.0;
  CHECK_THROWS_WITH(CheckRequirements(info, bad), Catch::Contains("overshoot is a fraction of the step"));
  bad = StepRequirements{};
  bad.steady_state_error = 1.0;
  CHECK_THROWS_WITH(CheckRequirements(info, bad), Catch::Contains("steady_state_error is a fraction of the step"));
  // Both are upper bounds: a settling bound below the rise bound is met by any response fast
  // enough (settled into 2 % by 0.05 s, it has risen 10-90 % within 0.05 s too), so it is no error.
  StepRequirements fast;
  fast.rise_time = 0.15;
  fast.settling_time = 0.05;
  CHECK_NOTHROW(CheckRequirements(info, fast));
}

}  // namespace
}  // namespace derrick::solvers
