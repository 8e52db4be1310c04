// Thesis 3.5: the coupled drilling plant (3.35)–(3.36) with the string of (3.43), and the small
// kinematic relations (3.2)–(3.3), (3.18), (3.20), (10.1).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/model/drilling_plant.h"
#include "derrick/model/gearbox.h"
#include "derrick/model/rotational_motion.h"
#include "support/jet_check.h"

namespace derrick::model {
namespace {

StringOptions Physical(int elements) {
  StringOptions o;
  o.pipes = 100;
  o.elements = elements;
  o.convention = StringConvention::kPhysical;
  return o;
}

TEST_CASE("3.5 drilling plant = hoist with W from the bit + string with the hook speed", "[model][drilling]") {
  const RigParams p = FieldRig();
  const auto drilling = MakeDrillingPlant<double>(p, Physical(2), {});
  const auto hoist = MakeHoistPlant<double>(p, 100);
  const auto torsional = MakeTorsionalPlant<double>(p, Physical(2), {});
  using D = std::decay_t<decltype(drilling)>;
  D::State x(drilling.num_states()), xd(drilling.num_states());
  x << 1.1e4, 3.0, -1.0, 0.01,  //
      800.0, 5.0, 0.3, 0.7, 0.2, 0.65, 0.1, 0.6;
  const D::Input u{1.2e4, 900.0, 2.0e3, 500.0, 10.0, BitContact::kOnBottom};
  drilling.CalcDerivatives(x, u, xd);

  // The same bit, evaluated by the rotational plant from the hook speed, gives W (3.33).
  TorsionalPlant<double>::State xt = x.tail(8);
  const TorsionalInput<double> ut{u.top_drive_command, x[3], u.rock_stiffness, u.rotational_disturbance,
                                  BitContact::kOnBottom};
  const double wob = torsional.BitEndAt(xt, ut).forces.wob;
  CHECK(wob == Approx(2 * M_PI * p.bit_radius * p.xi * u.rock_stiffness * x[3] / x[11]));
  HoistPlant<double>::State xh = x.head<4>(), xhd;
  hoist.CalcDerivatives(xh, HoistInput<double>{u.drawworks_command, wob, u.vertical_disturbance}, xhd);
  TorsionalPlant<double>::State xtd(8);
  torsional.CalcDerivatives(xt, ut, xtd);
  for (int i = 0; i < 4; ++i) CHECK(xd[i] == Approx(xhd[i]).epsilon(1e-14));
  for (int i = 0; i < 8; ++i) CHECK(xd[4 + i] == Approx(xtd[i]).epsilon(1e-14));
  // Off bottom the bit carries nothing: the hook feels no W.
  D::Input off = u;
  off.contact = BitContact::kOffBottom;
  D::State xo(drilling.num_states());
  drilling.CalcDerivatives(x, off, xo);
  hoist.CalcDerivatives(xh, HoistInput<double>{u.drawworks_command, 0.0, u.vertical_disturbance}, xhd);
  CHECK(xo[3] == Approx(xhd[3]).epsilon(1e-14));
}

TEST_CASE("drilling plant derivatives with Jet agree with central differences", "[model][drilling][jet]") {
  const RigParams p = FieldRig();
  auto f = [&p](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const auto plant = MakeDrillingPlant<S, 1>(p, Physical(1), {});
    using P = std::decay_t<decltype(plant)>;
    typename P::State x, xd;
    x << in[0], S(2.0), S(-1.0), in[1], S(700.0), S(1.0), S(0.2), in[2], S(0.1), in[3];
    plant.CalcDerivatives(x, typename P::Input{S(1.1e4), S(800.0), in[4], S(0.0), S(0.0), BitContact::kOnBottom}, xd);
    return std::vector<S>(xd.data(), xd.data() + xd.size());
  };
  // Slip phase (bit at 0.6 rad/s, far outside the 0.01 rad/s stick band), actuators unsaturated.
  testing::CheckJetAgainstCentralDifferences<5>(f, {1.1e4, 0.01, 0.7, 0.6, 2.0e3});
}

TEST_CASE("(3.2)-(3.3), (3.18), (3.20), (10.1) kinematics and forces", "[model][hoist]") {
  CHECK(DrumTorque(5.0, 10.0) == 50.0);
  CHECK(DrumSpeed(50.0, 10.0) == 5.0);
  // (3.20): the hook moves up (v < 0) when the drum winds on (φ̇ > 0).
  CHECK(HookSpeedFromDrum(2.0, 0.5, 4.0) == Approx(-0.25));
  // (10.1): x = −r·θ/(n·RG).
  CHECK(HookPositionFromMotorAngle(43.75 * 2.0, 0.0574, 2.0, 43.75) == Approx(-0.0574));
  // (3.18): Ff = τD/r + n·Id/r²·ẍ, and (3.9) with φ̈ = −(n/r)·ẍ gives the same force.
  const RigParams p = FieldRig();
  const VerticalMotion<double> vm(MakeHookParams<double>(p, 10), MakeDrumParams<double>(p));
  const HookLoad<double> l = vm.LoadAt(0.0);
  const double tau = 1e4, accel = 0.3;
  const double ff = VerticalMotion<double>::FastlineForce(l, tau, accel, p.lines);
  CHECK(ff == Approx(Drum<double>::FastlineForce(tau, -p.lines / l.drum.radius * accel, l.drum)));
}

TEST_CASE("(3.36) rigid rotational motion balances at the steady state", "[model][rotational]") {
  const RotationalMotionParams<double> r{500.0, 20.0, 0.0};
  // At ω = 3 rad/s with K = 0 the motor torque that balances C·ω, the bit torque and Dr is
  // Tm = C·ω + T − Dr; 500 N·m more accelerates Ir = 500 kg·m² at 1 rad/s².
  const double omega = 3.0, bit = 100.0, dr = -40.0;
  const double tm = r.damping * omega + bit - dr;
  CHECK(RotationalAcceleration(r, 0.0, omega, tm, bit, dr) == Approx(0.0).margin(1e-12));
  CHECK(RotationalAcceleration(r, 0.0, omega, tm + 500.0, bit, dr) == Approx(1.0));
  // And with Jets, against central differences, over the state, the torques and the parameters.
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const RotationalMotionParams<S> q{in[5], in[6], S(0.473)};
    return std::vector<S>{RotationalAcceleration(q, in[0], in[1], in[2], in[3], in[4])};
  };
  testing::CheckJetAgainstCentralDifferences<7>(f, {0.3, 3.0, 900.0, 100.0, -40.0, 500.0, 20.0});
}

}  // namespace
}  // namespace derrick::model
