// Thesis 5.5: hook speed profile (5.68)–(5.72), Table 5.1, and (10.11)–(10.12); position tripping 9.5.3.

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/reference_shaping.h"
#include "derrick/model/drum.h"
#include "derrick/model/hook.h"
#include "derrick/model/rig_params.h"
#include "derrick/units/units.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

TEST_CASE("Table 5.1: ti and Di for the six values of alpha", "[control][reference_shaping]") {
  struct Row {
    double alpha, wn_ti, di, di_exact;
  };
  // Columns: α, ωn·ti and Di·ωn/VSL as Table 5.1 prints them, and Di·ωn/VSL at the exact root of
  // (1 + x)e^(−x) = α (computed independently here by the closed form of (5.72) at that root).
  const std::vector<Row> table = {{0.2, 2.99, 1.7491, 1.749929},  {0.1, 3.89, 1.8796, 1.879549},
                                  {0.05, 4.74, 1.9411, 1.941295}, {0.01, 6.64, 1.9887, 1.988691},
                                  {0.001, 9.2, 1.9989, 1.998902}, {0.0, INFINITY, 2.0, 2.0}};
  for (const Row& row : table) {
    INFO("alpha = " << row.alpha);
    const double x = DecelerationTimeConstant(row.alpha);
    if (std::isinf(row.wn_ti)) {
      CHECK(std::isinf(x));
    } else {
      CHECK(std::abs((1.0 + x) * std::exp(-x) - row.alpha) < 1e-12);  // the defining equation
      // ti is printed to 2 decimals (9.2 to 1): half a unit of the last digit.
      const double half_digit = row.alpha == 0.001 ? 0.05 : 0.005;
      CHECK(std::abs(x - row.wn_ti) <= half_digit + 1e-9);
    }
    // (5.72) at the printed ti reproduces the printed Di to half a unit of its 4th decimal: the
    // table was computed from the rounded ti.
    CHECK(std::abs(DecelerationDistanceCoefficientAt(row.wn_ti) - row.di) <= 5e-5 + 1e-12);
    // At the exact root (what the library uses) the values differ from the table by up to 8.3e-4,
    // the effect of that rounding (α = 0.2: ti = 2.9943 instead of 2.99).
    CHECK(std::abs(DecelerationDistanceCoefficient(row.alpha) - row.di_exact) <= 1e-6);
    CHECK(std::abs(DecelerationDistanceCoefficient(row.alpha) - row.di) <= 8.5e-4);
    // The general-ξ routine (exact discretisation, interpolated crossing) agrees at ξ = 1.
    CHECK(DecelerationDistanceCoefficient(row.alpha, 1.0) ==
          Approx(DecelerationDistanceCoefficient(row.alpha)).epsilon(1e-6));
    // (5.72) in metres scales with VSL/ωn: 120 ft/min and ωn = 100 (9.5).
    const double vsl = 120 * units::kFeetPerMinute;
    CHECK(DecelerationDistance(vsl, 100.0, row.alpha) ==
          Approx(DecelerationDistanceCoefficient(row.alpha) * vsl / 100.0).epsilon(1e-15));
  }
  // (10.12) uses the α = 0.05 row on the prototype: Di = 1.9411·VSL/ωn.
  CHECK(std::abs(DecelerationDistanceCoefficientAt(4.74) - 1.9411) < 5e-5);
  CHECK_THROWS_AS(DecelerationTimeConstant(-0.1), InputError);
  CHECK_THROWS_AS(DecelerationTimeConstant(1.5), InputError);
}

TEST_CASE("(5.68) VSL: 120 ft/min with no pipes, about 40 ft/min with 100 pipes (9.5.4)", "[control][reference_shaping]") {
  const model::RigParams p = model::FieldRig();
  const double vsl_max = 120 * units::kFeetPerMinute;
  const double ws0 = NoPipeSubmergedWeight(p);
  CHECK(ws0 == Approx((p.m_cable0 + p.m_top) * p.g * model::BuoyancyFactor(p.mud_density, p.hook_density)));
  auto vsl_ft_min = [&](double pipes, double joystick) {
    const model::VerticalMotion<double> motion(model::MakeHookParams<double>(p, pipes), model::MakeDrumParams<double>(p));
    // 9.5.4 starts at −97 ft (x is positive down, so the hook is 29.6 m above the origin and less
    // cable hangs than at x = 0).
    const double ws = motion.LoadAt(-97 * units::kFoot).submerged_weight;
    return VerticalSpeedLevel(vsl_max, joystick, ws0, ws) / units::kFeetPerMinute;
  };
  // 100 pipes: 120·(mca0 + mT)/(mpipes + mT + mca(x)) = 120·51 t/150.8 t = 40.6 ft/min. The thesis
  // says "limited to about 40 ft/min" and plots 40; 2 % covers the cable mass it rounds away.
  const double loaded = vsl_ft_min(100, -1.0);
  CHECK(loaded == Approx(-40.0).epsilon(0.02));
  CHECK(loaded == Approx(-120.0 * 51000.0 / (100000.0 + 50000.0 + 1000.0 - 6 * 97 * units::kFoot)).epsilon(1e-12));
  // No pipes: the hook at −97 ft is lighter than Ws0 (cable wound up), and the ratio caps at 1.
  CHECK(vsl_ft_min(0, 1.0) == Approx(120.0).epsilon(1e-12));
  CHECK(vsl_ft_min(100, 0.5) == Approx(-0.5 * loaded).epsilon(1e-12));
  CHECK(vsl_ft_min(100, 3.0) == Approx(-loaded).epsilon(1e-12));  // joystick clamped to ±1
}

TEST_CASE("(5.69) shaper: exact samples of the second-order step response, bounded acceleration", "[control][reference_shaping]") {
  const double vsl = 120 * units::kFeetPerMinute, wn = 100.0, h = 1e-3;
  SECTION("xi = 1 (the thesis's choice): r = VSL(1 - (1 + wn t)e^(-wn t)), max r' = VSL wn/e") {
    SecondOrderShaper<double> s(wn, 1.0, h);
    double max_rate = 0.0;
    for (int k = 0; k <= 200; ++k) {
      const double t = k * h;
      const double distance = s.distance();
      const ShapedReference<double> r = s.Update(vsl);
      INFO("t = " << t);
      // Exact ZOH discretisation: only rounding and the 1e-25 Taylor truncation differ.
      CHECK(std::abs(r.speed - vsl * (1.0 - (1.0 + wn * t) * std::exp(-wn * t))) < 1e-12 * vsl);
      CHECK(std::abs(r.rate - vsl * wn * wn * t * std::exp(-wn * t)) < 1e-10 * vsl * wn);
      const double exact_distance = vsl * (t - 2.0 / wn + (t + 2.0 / wn) * std::exp(-wn * t));
      CHECK(std::abs(distance - exact_distance) < 1e-12 * vsl);
      max_rate = std::max(max_rate, std::abs(r.rate));
    }
    // The bound is reached at t = 1/ωn = 10 ms, a sample instant here.
    CHECK(max_rate <= vsl * wn / std::exp(1.0) * (1.0 + 1e-12));
    CHECK(max_rate == Approx(vsl * wn / std::exp(1.0)).epsilon(1e-10));
    // Settling: 4/(ξωn) = 40 ms (9.5); at 10/ωn the reference is within 0.05 % of VSL.
    CHECK(std::abs(s.speed() - vsl) < 5e-4 * vsl);
  }
  SECTION("xi = 0.5: the underdamped closed form") {
    const double z = 0.5, wd = wn * std::sqrt(1 - z * z);
    SecondOrderShaper<double> s(wn, z, h);
    for (int k = 0; k <= 200; ++k) {
      const double t = k * h;
      const double r = s.Update(vsl).speed;
      const double exact = vsl * (1 - std::exp(-z * wn * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t)));
      CHECK(std::abs(r - exact) < 1e-12 * vsl);
    }
  }
  SECTION("(5.71) deceleration from cruise: v = VSL(1 + wn t)e^(-wn t); it covers Di = 2 VSL/wn") {
    SecondOrderShaper<double> s(wn, 1.0, h);
    s.Reset(vsl, 0.0);
    CHECK(s.StoppingDistance() == Approx(2.0 * vsl / wn));
    for (int k = 0; k <= 100; ++k) {
      const double t = k * h;
      CHECK(std::abs(s.Update(0.0).speed - vsl * (1 + wn * t) * std::exp(-wn * t)) < 1e-12 * vsl);
    }
    // 101 samples: the distance to ωn·t = 10.1 is (5.72) at that time, exactly.
    CHECK(s.distance() == Approx(vsl / wn * DecelerationDistanceCoefficientAt(10.1)).epsilon(1e-12));
  }
}

TEST_CASE("(5.69) shaper derivatives with Jet agree with central differences", "[control][reference_shaping][jet]") {
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    SecondOrderShaper<S> s(in[0], in[1], 1e-3);
    for (int k = 0; k < 15; ++k) s.Update(S(0.6));
    return std::vector<S>{s.speed(), s.rate(), s.distance()};
  };
  testing::CheckJetAgainstCentralDifferences<2>(f, {100.0, 0.8});
}

// Trips with a hook that follows its reference exactly, so the test isolates the profile's logic:
// the measured position at each sample is the start plus the shaper's exact integral of r.
struct TripRun {
  double final_position;
  double decel_start = -1.0, arrival = -1.0;
  double moved_while_wrong_side = 0.0;
  TripPhase phase;
};
TripRun RunTrip(double wn, double zeta, double alpha, double start, double target, double vsl, double wrong_until,
                double duration) {
  const double h = 1e-3;
  PositionTrip<double> trip(wn, zeta, alpha, h);
  trip.SetTarget(target);
  TripRun run{};
  for (int k = 0; k * h < duration; ++k) {
    const double t = k * h;
    const double x = start + trip.shaper().distance();
    // 9.5.3: the joystick is first pushed the wrong way, then toward the target.
    const double level = t < wrong_until ? -vsl : vsl;
    const TripPhase before = trip.phase();
    trip.Update(x, level);
    if (t < wrong_until) run.moved_while_wrong_side = std::max(run.moved_while_wrong_side, std::abs(x - start));
    if (before != TripPhase::kDecelerating && trip.phase() == TripPhase::kDecelerating) run.decel_start = t;
    if (before != TripPhase::kArrived && trip.phase() == TripPhase::kArrived) run.arrival = t;
  }
  run.final_position = start + trip.shaper().distance();
  run.phase = trip.phase();
  return run;
}

TEST_CASE("position tripping (9.5.3) stops at the target", "[control][reference_shaping]") {
  // From −50 ft to −53 ft (up, so VSL < 0 with x positive down) at 120 ft/min, ωn = 100, ξ = 1.
  const double start = -50 * units::kFoot, target = -53 * units::kFoot;
  const double vsl = -120 * units::kFeetPerMinute, h = 1e-3;
  for (double alpha : {0.2, 0.05, 0.001}) {
    INFO("alpha = " << alpha);
    const TripRun run = RunTrip(100.0, 1.0, alpha, start, target, vsl, 0.5, 3.0);
    CHECK(run.moved_while_wrong_side == 0.0);  // "the hook doesn't move"
    CHECK(run.phase == TripPhase::kArrived);
    // Bound: the trigger is sampled (|VSL|·h/2 = 0.30 mm) and so is the cut-off at α·VSL (α·|VSL|·h).
    CHECK(std::abs(run.final_position - target) <= (0.5 + alpha) * std::abs(vsl) * h + 1e-9);
    // 3 ft at 2 ft/s starting at 0.5 s: while cruising the hook is 2·VSL/ωn behind a hook that had
    // jumped to VSL (the acceleration's lag), and the deceleration starts Di(α) before the target,
    // so at 0.5 + 1.5 + (2 − Di·ωn/VSL)/ωn s. The thesis reports 1.9 s (its hook lags its reference
    // through the CPID loop); the margin is two samples.
    CHECK(run.decel_start == Approx(0.5 + 1.5 + (2.0 - DecelerationDistanceCoefficient(alpha)) / 100.0).margin(2e-3));
  }
  SECTION("alpha = 0 decelerates asymptotically to the target") {
    const TripRun run = RunTrip(100.0, 1.0, 0.0, start, target, vsl, 0.5, 3.0);
    CHECK(run.phase == TripPhase::kDecelerating);
    CHECK(std::abs(run.final_position - target) <= 0.5 * std::abs(vsl) * h + 1e-9);
  }
  SECTION("xi = 0.7 uses the numerically integrated tail") {
    // The underdamped deceleration crosses zero within a sample near its end; the cut-off must
    // catch that crossing (also for α = 0), or the hook would swing back by 0.6 mm.
    for (double a : {0.2, 0.05, 0.001, 0.0}) {
      INFO("alpha = " << a);
      const TripRun run = RunTrip(100.0, 0.7, a, start, target, vsl, 0.0, 3.0);
      CHECK(run.phase == TripPhase::kArrived);
      CHECK(std::abs(run.final_position - target) <= (0.5 + a) * std::abs(vsl) * h + 1e-9);
    }
  }
  SECTION("downward, 100 pipes: 40 ft/min") {
    const double slow = 40.5 * units::kFeetPerMinute;
    const TripRun run = RunTrip(100.0, 1.0, 0.05, -97 * units::kFoot, -90 * units::kFoot, slow, 0.0, 12.0);
    CHECK(run.phase == TripPhase::kArrived);
    CHECK(std::abs(run.final_position - -90 * units::kFoot) <= (0.5 + 0.05) * slow * h + 1e-9);
  }
}

}  // namespace
}  // namespace derrick::control
