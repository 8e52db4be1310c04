// Thesis 5.8: stick-slip mitigation by WOB manipulation (5.76)–(5.79), the soft-torque top drive
// (5.8.4), and the stick-slip severity index.

#include <cmath>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/pi_controller.h"
#include "derrick/control/soft_torque.h"
#include "derrick/control/stick_slip_mitigation.h"
#include "derrick/model/drag_bit.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "derrick/units/units.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

WobManipulationParams<double> FieldManipulation(double p) {
  const model::RigParams rig = model::FieldRig();
  // 9.1.2's operating point: 3 ft/min at 6 rpm, with a rock stiffness of 1e6 Pa.
  return {rig.bit_radius, 1e6, rig.xi, 3 * units::kFeetPerMinute, 6 * units::kRpm, p};
}

TEST_CASE("(5.76)-(5.79) WOB manipulation: W0, KW and Wman with P = 2", "[control][stick_slip]") {
  const WobManipulation<double> m(FieldManipulation(2.0));
  const auto& q = m.params();
  const double nominal = 2 * M_PI * q.bit_radius * q.rock_stiffness * q.xi * q.hook_speed_reference / q.rotary_speed_reference;
  CHECK(m.NominalWob() == Approx(nominal).epsilon(1e-15));
  // The nominal WOB is the drag bit's (3.33) at the reference speeds.
  const model::DragBit<double> bit(model::MakeDragBitParams<double>(model::FieldRig()));
  CHECK(m.NominalWob() == Approx(bit.Forces(q.hook_speed_reference, q.rotary_speed_reference, q.rock_stiffness,
                                            model::BitContact::kOnBottom).wob).epsilon(1e-12));
  CHECK(m.MinimumWob() == Approx(nominal / 2));                              // (5.77)
  CHECK(m.Gain() == Approx(nominal / (2 * q.rotary_speed_reference)));       // (5.78)
  CHECK(m.Evaluate(q.rotary_speed_reference) == Approx(nominal));            // ωb → ωref
  CHECK(m.Evaluate(0.0) == Approx(nominal / 2));                             // ωb → 0: W0
  CHECK(m.Evaluate(-0.5 * q.rotary_speed_reference) == Approx(0.75 * nominal));  // |ωb|
  CHECK(m.Evaluate(2.0 * q.rotary_speed_reference) == Approx(1.5 * nominal));
  // (5.76) with (5.77)–(5.78) is (5.79).
  for (double p : {1.0, 2.0, 3.0, 7.0}) {
    const WobManipulation<double> mp(FieldManipulation(p));
    for (double wb : {0.0, 0.1, 0.4, 0.628, 1.5}) {
      const double w579 = mp.NominalWob() * ((p - 1) / p * wb / q.rotary_speed_reference + 1 / p);
      CHECK(mp.Evaluate(wb) == Approx(w579).epsilon(1e-14));
    }
  }
  // P = 1 is no manipulation.
  const WobManipulation<double> none(FieldManipulation(1.0));
  CHECK(none.Evaluate(0.0) == Approx(nominal));
  CHECK(none.Gain() == 0.0);
  // The hook speed that realises Wman on the drag bit inverts (3.33).
  const double wb = 0.3, w = m.Evaluate(wb);
  const double v = m.HookSpeedFor(w, wb, model::FieldRig().omega_guard);
  CHECK(bit.Forces(v, wb, q.rock_stiffness, model::BitContact::kOnBottom).wob == Approx(w).epsilon(1e-12));
  CHECK_THROWS_AS(WobManipulation<double>(FieldManipulation(0.5)), InputError);
}

TEST_CASE("(5.79) WOB manipulation derivatives with Jet agree with central differences", "[control][stick_slip][jet]") {
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const WobManipulation<S> m({S(0.3), in[0], S(0.6), S(0.01524), in[1], 2.0});
    return std::vector<S>{m.Evaluate(in[2])};
  };
  testing::CheckJetAgainstCentralDifferences<3>(f, {1e6, 0.628, 0.3});
}

TEST_CASE("stick-slip severity (max - min)/(2 mean) of a sine is a/m", "[control][stick_slip]") {
  // ωb = m + a·sin(2πk/400) over 5 periods: the samples include both peaks, and the sine sums to 0
  // over whole periods, so the index is a/m to rounding.
  const double m = 6.0, a = 4.5;
  std::vector<double> w;
  for (int k = 0; k < 2000; ++k) w.push_back(m + a * std::sin(2 * M_PI * k / 400.0));
  CHECK(StickSlipSeverity(w) == Approx(a / m).epsilon(1e-12));
  CHECK(StickSlipSeverity(std::vector<double>(10, 3.0)) == 0.0);
  CHECK(std::isinf(StickSlipSeverity(std::vector<double>{-1.0, 1.0, 0.0})));  // mean 0: not turning
  CHECK_THROWS_AS(StickSlipSeverity(std::vector<double>{}), InputError);
  CHECK_THROWS_AS(StickSlipSeverity(std::vector<double>{1.0, NAN}), InputError);
}

TEST_CASE("soft torque gain gives the BHA mode the chosen damping ratio", "[control][stick_slip]") {
  const double k = 7467.7, ib = 394.3;
  for (double zeta : {0.5, 0.7, 1.0}) {
    const double kt = SoftTorqueGain(k, ib, zeta);
    // θ̈ + kt·K·θ̇ + (K/Ib)·θ = 0: ζ = kt·K/(2·√(K/Ib)).
    CHECK(kt * k / (2.0 * std::sqrt(k / ib)) == Approx(zeta).epsilon(1e-14));
  }
}

// The 2-inertia string of 100 pipes (physical convention: K = G·JP/L = 7468 N·m/rad, Ir = 505.8,
// Ib = 394.3 kg·m², ω0 = √(K/Ib) = 4.35 rad/s) turning at 100 rpm against a constant friction load
// at the bit: W = Rb·ε·nb·ln (the wear-flat term of (3.26)) with no hook motion, so Tb = Rb·W·μb(ωb)
// ≈ 1008 N·m at ε = 7e5 Pa, whose Stribeck slope is negligible above 8 rad/s. The field top-drive
// actuator (3.1) is included. The string starts in its steady twist with the bit 2 rad/s fast: an
// initial torsional oscillation.
struct DecayResult {
  double amplitude_0_1, amplitude_4_5, amplitude_9_10;  // (max − min)/2 of ωb in each window, rad/s
  double mean_9_10;
};
template <class Controller>
DecayResult RunDecay(Controller& controller) {
  const model::RigParams p = model::FieldRig();
  model::StringOptions so;
  so.pipes = 100;
  so.elements = 1;
  so.convention = model::StringConvention::kPhysical;
  model::BitEndOptions bo;
  bo.force_model = model::BitForceModel::kCuttingAndFriction;
  // Dynamic size: GCC's -Warray-bounds misfires on the fixed-size <double, 1> plant at -O2, because
  // it cannot see that the string's intermediate-lump loop is empty for one element.
  const auto plant = model::MakeTorsionalPlant<double>(p, so, bo);
  using P = std::decay_t<decltype(plant)>;
  const model::StringCoefficients c = model::ComputeStringCoefficients(p, 100, 1, so.convention, so.split);
  const double w_ref = 100 * units::kRpm;
  P::State x(plant.num_states());
  P::Input u{0.0, 0.0, 7e5, 0.0, model::BitContact::kOnBottom};
  x << 0, 0, 0, w_ref, 0, w_ref;
  const double load = plant.BitEndAt(x, u).friction.total;
  x[0] = load + p.c_top * w_ref + p.t_coulomb_top;  // the holding torque
  x[2] = load / c.stiffness;                        // the steady twist
  x[5] += 2.0;
  u.motor_command = x[0];
  struct Loop {
    Controller& ctl;
    const P& plant;
    double w_ref;
    std::vector<double> t, wb;
    void Exogenous(int64_t, double, P::Input&) {}
    void Sample(int64_t, double, const P::State& x, P::Input& u) {
      const double measured_torque = plant.actuator().Output(x[0], u.motor_command);
      u.motor_command = ctl.Update(LoopInput<double>{w_ref, x[3], 0.0, measured_torque});
    }
    void Log(int64_t, double time, const P::State& x, const P::Input&) {
      t.push_back(time);
      wb.push_back(x[5]);
    }
  } loop{controller, plant, w_ref, {}, {}};
  controller.Reset(x[0] / 1e4);  // bumpless: the integral holds the initial torque (ki = 1e4)
  sim::Simulate(plant, sim::MakeClock(1e-4, 10.0, 1e-3, 1e-3, "soft torque"), loop, x, u);
  auto window = [&](double a, double b, bool mean) {
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    int n = 0;
    for (size_t i = 0; i < loop.t.size(); ++i) {
      if (loop.t[i] < a || loop.t[i] >= b) continue;
      lo = std::min(lo, loop.wb[i]);
      hi = std::max(hi, loop.wb[i]);
      sum += loop.wb[i];
      ++n;
    }
    return mean ? sum / n : 0.5 * (hi - lo);
  };
  return {window(0, 1, false), window(4, 5, false), window(9, 10, false), window(9, 10, true)};
}

// The baseline: the same stiff speed PI without torque feedback, through control::PiController.
struct StiffPi {
  PiController<double> pi{{2e4, 1e4, 1e5}, 1e-3};
  double Update(const LoopInput<double>& in) { return pi.Update(in.reference - in.measurement); }
  void Reset(double integral) { pi.Reset(integral); }
};

TEST_CASE("soft torque damps an initial torsional oscillation faster than a stiff PI", "[control][stick_slip][soft_torque]") {
  const model::RigParams p = model::FieldRig();
  const model::StringCoefficients c =
      model::ComputeStringCoefficients(p, 100, 1, model::StringConvention::kPhysical, model::InertiaSplit::kEqual);
  const double w0 = std::sqrt(c.stiffness / c.ib);
  // Tuning rule of soft_torque.h: ζ = 1, ωhp = ω0/10, the same stiff PI (kp/Ir = 40 rad/s ≈ 9·ω0,
  // kp = 23/kt, ki ≈ kp·ω0/9).
  SoftTorqueController<double> soft({2e4, 1e4, SoftTorqueGain(c.stiffness, c.ib, 1.0), w0 / 10, c.ir, 1e5}, 1e-3);
  StiffPi stiff;
  const DecayResult s = RunDecay(soft);
  const DecayResult r = RunDecay(stiff);
  INFO("stiff PI: " << r.amplitude_0_1 << ", " << r.amplitude_4_5 << ", " << r.amplitude_9_10);
  INFO("soft torque: " << s.amplitude_0_1 << ", " << s.amplitude_4_5 << ", " << s.amplitude_9_10);
  // Measured (rad/s, half peak-to-peak of ωb): stiff PI 1.89, 0.81, 0.29 at 0–1, 4–5, 9–10 s, a decay
  // rate of about 0.2 1/s (ζ ≈ 0.05 from the PI's finite stiffness); soft torque 1.02, 0.026,
  // 0.0011. The bounds leave a factor of 2 either way.
  CHECK(r.amplitude_4_5 > 0.4 * r.amplitude_0_1);
  CHECK(r.amplitude_9_10 > 0.15);
  CHECK(s.amplitude_4_5 < 0.05);
  CHECK(s.amplitude_9_10 < 0.003);
  CHECK(s.amplitude_4_5 < 0.1 * r.amplitude_4_5);
  // The high-pass keeps the average speed: the bit turns at the reference once the mode has gone.
  CHECK(s.mean_9_10 == Approx(100 * units::kRpm).epsilon(1e-3));
}

TEST_CASE("soft torque controller derivatives with Jet agree with central differences", "[control][stick_slip][jet]") {
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    SoftTorqueController<S> ctl({in[0], S(1e4), in[1], S(0.4), S(500.0), S(1e5)}, 1e-3);
    S u(0.0), w(10.0);
    for (int k = 0; k < 5; ++k) {
      u = ctl.Update(LoopInput<S>{S(10.5), w, S(0.0), S(1000.0) + S(100.0 * k)});
      w += S(0.01) * (u - S(1000.0)) / S(500.0);
    }
    return std::vector<S>{u, ctl.speed_command()};
  };
  testing::CheckJetAgainstCentralDifferences<2>(f, {2e4, 1.2e-3});
}

}  // namespace
}  // namespace derrick::control
