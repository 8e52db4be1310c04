// Thesis 5.6: the three WOB-limiting architectures (5.73)–(5.75), results in 9.2.5.

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/wob_limiter.h"
#include "derrick/units/units.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

constexpr double kWmax = 650.0 * units::kPoundForce;  // 2891.3 N
constexpr double kOmegaMax = 220.0 * units::kRpm;
// The prototype's bit (10.6.5): W ≈ k·v with k ≈ 7025 N per m/s.
constexpr double kBit = 7025.0;
// A drag bit (3.33): W ∝ v/ω, scaled to be the prototype's k·v at the reference 100 rpm.
constexpr double kOmegaRef = 100.0 * units::kRpm;
double DragBitWob(double v, double omega) { return kBit * v * kOmegaRef / omega; }

WobLimiterOptions Printed() {
  WobLimiterOptions o;
  o.form = WobLimitForm::kAsPrinted;
  return o;
}

TEST_CASE("(5.73)-(5.75) as printed: the law values", "[control][wob]") {
  const DrillingReferences<double> ref{0.4, kOmegaRef};
  SECTION("(5.73): v = ROP - ROP (W - Wmax)/Wmax above the limit, ROP below") {
    RopWobLimiter<double> lim(Printed());
    CHECK(lim.Update(0.9 * kWmax, ref).hook_speed == 0.4);
    CHECK(lim.Update(kWmax, ref).hook_speed == 0.4);
    const DrillingReferences<double> out = lim.Update(1.25 * kWmax, ref);
    CHECK(out.hook_speed == Approx(0.4 * 0.75));
    CHECK(out.rotary_speed == kOmegaRef);
  }
  SECTION("(5.74): w = wref + wref (W - Wmax)/Wmax") {
    RotarySpeedWobLimiter<double> lim(Printed());
    CHECK(lim.Update(0.5 * kWmax, ref).rotary_speed == kOmegaRef);
    const DrillingReferences<double> out = lim.Update(1.5 * kWmax, ref);
    CHECK(out.rotary_speed == Approx(1.5 * kOmegaRef));
    CHECK(out.hook_speed == 0.4);
  }
  SECTION("(5.75): RPM first; beyond wmax = 220 rpm, w = wmax and v = ROP - ROP e") {
    CombinedWobLimiter<double> lim(Printed());
    const DrillingReferences<double> mild = lim.Update(1.6 * kWmax, ref);  // 160 rpm ≤ 220
    CHECK(mild.rotary_speed == Approx(160.0 * units::kRpm));
    CHECK(mild.hook_speed == 0.4);
    const DrillingReferences<double> hard = lim.Update(2.5 * kWmax, ref);  // 250 rpm > 220
    CHECK(hard.rotary_speed == Approx(kOmegaMax));
    CHECK(hard.hook_speed == Approx(0.4 * (1.0 - 1.5)));  // printed law: negative past 2·Wmax
    CHECK(lim.Update(0.99 * kWmax, ref).hook_speed == 0.4);
  }
}

TEST_CASE("(5.73) as printed leaves a steady excess W* = 2q/(1+q) Wmax on W = k v", "[control][wob]") {
  // The algebraic loop W = k·v(W), relaxed by a first-order lag so that it settles.
  const double rop = 0.8;  // unlimited W = 5620 N, q = 1.94
  const double q = kBit * rop / kWmax;
  RopWobLimiter<double> lim(Printed());
  double w = 0.0;
  for (int k = 0; k < 2000; ++k) w += 0.05 * (kBit * lim.Update(w, {rop, kOmegaRef}).hook_speed - w);
  CHECK(w == Approx(2.0 * q / (1.0 + q) * kWmax).epsilon(1e-9));
  CHECK(w > 1.3 * kWmax);  // this is why the incremental form is the default
}

// The incremental form's bound on a static bit: after W has once reached Wmax it can exceed it only
// by the relative growth of the references since the command it measures, ROP_{k−1}/ROP_{k−2}
// (W_k is the W of the command of sample k − 1). Rounding adds 1e-12.
double StaticBound(double rop_prev, double rop_prev2) {
  return kWmax * std::max(1.0, rop_prev2 > 0.0 ? rop_prev / rop_prev2 : 1.0) * (1.0 + 1e-12);
}

TEST_CASE("architecture 1 (5.73), incremental: W <= 650 lb on W = k v while ROP ramps past the limit", "[control][wob]") {
  RopWobLimiter<double> lim;  // defaults: 650 lb, incremental, g = 1
  const double h = 1e-3;
  double v = 0.0, w = 0.0, rop_prev = 0.0, rop_prev2 = 0.0, worst_excess = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double rop = std::min(1.0, k * h / 2.0);  // 0 → 1 m/s in 2 s: unlimited W up to 7025 N
    w = kBit * v;                                   // static bit: the W of the last command
    CHECK(w <= StaticBound(rop_prev, rop_prev2));
    worst_excess = std::max(worst_excess, w / kWmax - 1.0);
    const DrillingReferences<double> out = lim.Update(w, {rop, kOmegaRef});
    CHECK(out.rotary_speed == kOmegaRef);  // architecture 1 only touches v
    v = out.hook_speed;
    rop_prev2 = rop_prev;
    rop_prev = rop;
  }
  // The ramp meets the limit at v = 0.41 m/s, where one sample adds 0.12 % to the ROP: that is the
  // largest excess. Once the ROP is held, W sits at Wmax exactly.
  CHECK(worst_excess < 1.3e-3);
  CHECK(w == Approx(kWmax).epsilon(1e-12));
  CHECK(v == Approx(kWmax / kBit).epsilon(1e-12));
  // Off bottom (W = 0) gives the reference back at once.
  CHECK(lim.Update(0.0, {1.0, kOmegaRef}).hook_speed == 1.0);
}

TEST_CASE("architecture 1 with g < 1 converges geometrically to Wmax from a step", "[control][wob]") {
  WobLimiterOptions o;
  o.gain = 0.3;
  RopWobLimiter<double> lim(o);
  double v = 1.0, w = 0.0;
  for (int k = 0; k < 200; ++k) {
    w = kBit * v;
    v = lim.Update(w, {1.0, kOmegaRef}).hook_speed;
  }
  // log(W/Wmax) shrinks by (1 − g) per sample: after 200 samples (0.7^200 ≈ 1e-31) only rounding is left.
  CHECK(w == Approx(kWmax).epsilon(1e-12));
}

TEST_CASE("architecture 2 (5.74), incremental: W <= 650 lb on the drag bit W ∝ v/w by raising the RPM", "[control][wob]") {
  RotarySpeedWobLimiter<double> lim;
  const double rop = 0.6;  // unlimited W = 4215 N = 1.458·Wmax: needs 145.8 rpm, below ωmax
  DrillingReferences<double> cmd{0.0, kOmegaRef};
  double w = 0.0, rop_prev = 0.0, rop_prev2 = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double r = rop * std::min(1.0, k / 1000.0);
    w = DragBitWob(cmd.hook_speed, cmd.rotary_speed);
    CHECK(w <= StaticBound(rop_prev, rop_prev2));
    cmd = lim.Update(w, {r, kOmegaRef});
    CHECK(cmd.hook_speed == r);  // architecture 2 only touches ω
    rop_prev2 = rop_prev;
    rop_prev = r;
  }
  CHECK(w == Approx(kWmax).epsilon(1e-12));
  CHECK(cmd.rotary_speed == Approx(kOmegaRef * kBit * rop / kWmax).epsilon(1e-12));
  CHECK(cmd.rotary_speed / units::kRpm == Approx(145.8).epsilon(1e-3));
}

// Ramps the ROP to 1.2 m/s at ωref = 100 rpm on the drag bit: unlimited W = 8430 N = 2.92·Wmax,
// which would need 292 rpm.
struct CombinedRun {
  DrillingReferences<double> cmd{0.0, kOmegaRef};
  double w = 0.0;
  bool rpm_rose_first = true, bounded = true;
  int first_rop_cut = -1;
};
constexpr double kRopFinal = 1.2;
CombinedRun RampCombined(CombinedWobLimiter<double>& lim) {
  CombinedRun run;
  double rop_prev = 0.0, rop_prev2 = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double rop = kRopFinal * std::min(1.0, k / 2000.0);
    run.w = DragBitWob(run.cmd.hook_speed, run.cmd.rotary_speed);
    run.bounded = run.bounded && run.w <= StaticBound(rop_prev, rop_prev2);
    run.cmd = lim.Update(run.w, {rop, kOmegaRef});
    if (run.cmd.hook_speed < rop * (1.0 - 1e-12)) {
      if (run.first_rop_cut < 0) run.first_rop_cut = k;
      // Whenever the ROP is cut, the RPM is at its limit.
      run.rpm_rose_first = run.rpm_rose_first && std::abs(run.cmd.rotary_speed - kOmegaMax) < 1e-12 * kOmegaMax;
    }
    run.bounded = run.bounded && run.cmd.rotary_speed <= kOmegaMax * (1.0 + 1e-12);
    rop_prev2 = rop_prev;
    rop_prev = rop;
  }
  return run;
}

TEST_CASE("architecture 3 (5.75), incremental: RPM rises to 220 rpm before the ROP is lowered", "[control][wob]") {
  CombinedWobLimiter<double> lim;
  const CombinedRun run = RampCombined(lim);
  CHECK(run.rpm_rose_first);
  CHECK(run.bounded);
  // The ROP is first cut once the unlimited W passes 2.2·Wmax, at 2.2/2.92 of the ramp (k ≈ 1508).
  CHECK(run.first_rop_cut == Approx(2000.0 * 2.2 * kWmax / (kBit * kRopFinal)).margin(2.0));
  CHECK(run.w == Approx(kWmax).epsilon(1e-12));
  CHECK(run.cmd.rotary_speed == Approx(kOmegaMax));
  // v = Wmax·ωmax/(k·ωref): what the bit takes at 220 rpm.
  CHECK(run.cmd.hook_speed == Approx(kWmax * kOmegaMax / (kBit * kOmegaRef)).epsilon(1e-12));
}

TEST_CASE("architecture 3 (5.75), incremental: on the way back the ROP is restored before the RPM", "[control][wob]") {
  WobLimiterOptions o;
  o.gain = 0.2;  // gradual, so that the order is visible sample by sample
  CombinedWobLimiter<double> lim(o);
  CombinedRun run = RampCombined(lim);
  REQUIRE(run.cmd.rotary_speed == Approx(kOmegaMax));
  // The rock softens: the same v and ω now give a third of the W (unlimited W = 0.97·Wmax).
  bool rop_first = true;
  for (int k = 0; k < 400; ++k) {
    const double w = DragBitWob(run.cmd.hook_speed, run.cmd.rotary_speed) / 3.0;
    run.cmd = lim.Update(w, {kRopFinal, kOmegaRef});
    const bool rop_low = run.cmd.hook_speed < kRopFinal * (1.0 - 1e-12);
    const bool rpm_high = run.cmd.rotary_speed > kOmegaMax * (1.0 - 1e-12);
    rop_first = rop_first && (!rop_low || rpm_high);  // the RPM comes down only at full ROP
  }
  CHECK(rop_first);
  CHECK(run.cmd.hook_speed == Approx(kRopFinal).epsilon(1e-12));
  CHECK(run.cmd.rotary_speed == Approx(kOmegaRef).epsilon(1e-12));
}

TEST_CASE("WOB limiters carry Jet derivatives through the incremental law", "[control][wob][jet]") {
  // d(command)/d(W, ROP, ωref) over a few samples of architecture 3 with ω at the limit.
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    CombinedWobLimiter<S> lim;
    DrillingReferences<S> cmd{in[1], in[2]};
    cmd = lim.Update(in[0], cmd);
    for (int k = 0; k < 3; ++k) cmd = lim.Update(in[0] * S(1.0 + 0.1 * k), {in[1], in[2]});
    return std::vector<S>{cmd.hook_speed, cmd.rotary_speed};
  };
  testing::CheckJetAgainstCentralDifferences<3>(f, {1.5 * kWmax, 0.5, kOmegaRef});
  CHECK_THROWS_AS(RopWobLimiter<double>(WobLimiterOptions{.gain = 2.0}), InputError);
}

}  // namespace
}  // namespace derrick::control
