// Thesis 3.3–3.5 and 3.9.3: drag bit (3.21)–(3.34), friction (3.55)–(3.62), absorber (5.80).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/model/actuator.h"
#include "derrick/model/drag_bit.h"
#include "derrick/model/friction.h"
#include "support/jet_check.h"

namespace derrick::model {
namespace {

TEST_CASE("(3.32)-(3.34) depth of cut and the drilling WOB and TOB", "[model][bit]") {
  const RigParams p = FieldRig();
  const DragBit<double> bit(MakeDragBitParams<double>(p));
  const double v = 3 * 0.3048 / 60, w = 6 * M_PI / 30, eps = 1e6;
  const BitForces<double> f = bit.Forces(v, w, eps, BitContact::kOnBottom);
  CHECK(f.depth_of_cut == Approx(2 * M_PI * v / w));
  CHECK(f.wob == Approx(2 * M_PI * p.bit_radius * p.xi * eps * v / w));           // (3.33)
  CHECK(f.torque == Approx(M_PI * p.bit_radius * p.bit_radius * eps * v / w));    // (3.34)
  // The guard ε0 of (3.32) caps d at ω = 0, and an upward hook cuts nothing.
  CHECK(bit.DepthOfCut(v, 0.0) == Approx(2 * M_PI * v / p.omega_guard));
  CHECK(bit.DepthOfCut(-v, w) == 0.0);
  // Off bottom (tripping, reaming) W = T = 0.
  const BitForces<double> off = bit.Forces(v, w, eps, BitContact::kOffBottom);
  CHECK(off.wob == 0.0);
  CHECK(off.torque == 0.0);
}

TEST_CASE("(3.24)-(3.26) friction part of the drag bit", "[model][bit]") {
  const RigParams p = FieldRig();
  const DragBit<double> cut(MakeDragBitParams<double>(p));
  const DragBit<double> both(MakeDragBitParams<double>(p), BitForceModel::kCuttingAndFriction);
  const double eps = 2e6;
  const BitForces<double> a = cut.Forces(0.01, 1.0, eps, BitContact::kOnBottom);
  const BitForces<double> b = both.Forces(0.01, 1.0, eps, BitContact::kOnBottom);
  const double wf = p.bit_radius * eps * p.blades * p.wear_flat;
  CHECK(b.wob - a.wob == Approx(wf));
  CHECK(b.torque - a.torque == Approx(0.5 * p.gamma_wear * p.mu_rock * p.bit_radius * wf));
  // (3.27) against a hand value.
  CHECK(both.DrillingStrengthBit(1.0, 2.0) == Approx(1 - 1.2 * 0.6 * 0.6 + 0.6 * 0.6 * 2.0));
}

TEST_CASE("(3.57) stick, stick-slip transient and slip branches", "[model][friction]") {
  const RigParams p = FieldRig();
  const BitFriction<double> fr(MakeBitFrictionParams<double>(p));
  const double wob = 1e4;
  const double tsb = p.bit_radius * wob * p.mu_static_bit;  // (3.59) = 600 N·m
  // Stick: inside the band and below the static limit, the friction equals the applied torque.
  auto stick = fr.Evaluate(0.5 * p.stick_band, 0.5 * tsb, wob);
  CHECK(stick.phase == FrictionPhase::kStick);
  CHECK(stick.dry == Approx(0.5 * tsb));
  // Transient: inside the band but the applied torque exceeds Tsb.
  auto trans = fr.Evaluate(0.5 * p.stick_band, -2.0 * tsb, wob);
  CHECK(trans.phase == FrictionPhase::kStickSlipTransient);
  CHECK(trans.dry == Approx(-tsb));
  // Slip: Tdb = Rb·W·μb(ω) with the Stribeck curve (3.61).
  const double w = 2.0;
  auto slip = fr.Evaluate(w, 0.0, wob);
  CHECK(slip.phase == FrictionPhase::kSlip);
  const double mu = 0.1 + (0.2 - 0.1) * std::exp(-0.9 * w);
  CHECK(slip.dry == Approx(p.bit_radius * wob * mu));
  CHECK(slip.total == Approx(p.c_bit * w + p.bit_radius * wob * mu));  // (3.56)
  // μb runs from μsb at rest to μcb at high speed; Tcb (3.62) is the high-speed limit.
  CHECK(fr.Coefficient(0.0) == Approx(0.2));
  CHECK(fr.Coefficient(100.0) == Approx(0.1));
  CHECK(fr.CoulombTorque(wob) == Approx(p.bit_radius * wob * 0.1));
  CHECK(TopDriveFriction(-2.0, 0.18, 0.5) == Approx(-0.36 - 0.5));  // (3.55)
  CHECK(AbsorberTorque(1.0, 2.0, 0.5, 1.0, 1e5, 4e5) == Approx(1e5 * 0.5 + 4e5 * 1.0));  // (5.80)
}

TEST_CASE("(3.1) actuator: second-order step response and saturation", "[model][actuator]") {
  const Actuator<double> act(ActuatorParams<double>{50.0, 1.0, 100.0});
  // Critically damped: τ(t) = u·(1 − (1 + ωn t)e^(−ωn t)). Integrate with small Euler steps.
  double tau = 0, rate = 0, xd[2];
  const double h = 1e-6;
  for (int k = 0; k < 100000; ++k) {  // 0.1 s
    act.CalcDerivatives(tau, rate, 80.0, xd);
    tau += h * xd[0];
    rate += h * xd[1];
  }
  const double wt = 50.0 * 0.1;
  CHECK(tau == Approx(80.0 * (1 - (1 + wt) * std::exp(-wt))).epsilon(1e-4));
  CHECK(act.Output(150.0, 150.0) == 100.0);
  CHECK(act.Output(-150.0, 0.0) == -100.0);
  const Actuator<double> ideal(ActuatorParams<double>{50.0, 1.0, 100.0, true});
  CHECK(ideal.Output(0.0, 42.0) == 42.0);
}

TEST_CASE("bit models with Jet agree with central differences", "[model][bit][jet]") {
  const RigParams p = FieldRig();
  auto f = [&p](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const DragBit<S> bit(MakeDragBitParams<S>(p), BitForceModel::kCuttingAndFriction);
    const BitFriction<S> fr(MakeBitFrictionParams<S>(p));
    const BitForces<S> f = bit.Forces(in[0], in[1], in[2], BitContact::kOnBottom);
    const BitFrictionResult<S> r = fr.Evaluate(in[1], in[3], f.wob);
    return std::vector<S>{f.wob, f.torque, f.depth_of_cut, r.total, r.dynamic};
  };
  testing::CheckJetAgainstCentralDifferences<4>(f, {0.02, 1.5, 3e5, 50.0});
}

}  // namespace
}  // namespace derrick::model
