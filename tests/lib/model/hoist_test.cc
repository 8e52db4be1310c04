// Thesis chapter 3 hoisting system: (3.4)–(3.20), (5.43)–(5.44), (10.1)–(10.4).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/model/drum.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/hoisting_efficiency.h"
#include "derrick/model/hook.h"
#include "derrick/units/units.h"
#include "support/jet_check.h"

namespace derrick::model {
namespace {

TEST_CASE("(3.10) hoisting efficiency E = 0.8736 for K = 0.9615, n = 6", "[model][hoist]") {
  // The formula gives 0.873571; the thesis rounds it to 0.874 in (3.10) and uses 0.873 in the
  // power example. 0.8736 is the four-digit value.
  CHECK(HoistingEfficiency(0.9615, 6) == Approx(0.8736).epsilon(5e-5));
  CHECK(HoistingEfficiency(1.0, 2) == 1.0);
}

TEST_CASE("(3.12) input power for 1 ft/s with Ws = 3e6 N is 1404.6 hp", "[model][hoist]") {
  const double e = HoistingEfficiency(0.9615, 6);
  const double p = RequiredInputPower(1.0 * units::kFoot, e, 3e6) / units::kHorsepower;
  // The thesis computes 1404.6 hp with E rounded to 0.873; the unrounded E = 0.873571 gives
  // 1403.7 hp, 0.064 % lower, so 0.1 % bounds the rounding of E and nothing else.
  CHECK(p == Approx(1404.6).epsilon(1e-3));
  CHECK(RequiredInputPower(1.0 * units::kFoot, 0.873, 3e6) / units::kHorsepower == Approx(1404.6).epsilon(1e-4));
  CHECK(MaxHoistingSpeed(p * units::kHorsepower, e, 3e6) == Approx(units::kFoot).epsilon(1e-12));
}

TEST_CASE("(3.4) drum layers: j layers at x = 0, one fewer per layer paid out", "[model][drum]") {
  const RigParams p = FieldRig();
  const Drum<double> drum(MakeDrumParams<double>(p));
  const double d = 2.0 * p.r_cable;
  CHECK(drum.At(0.0).radius == Approx(p.r1 + 10 * d));  // r = R1 + j·2rc = 0.581 m
  const double travel_j = 2 * M_PI * p.rows * (p.r1 + 10 * d) / p.lines;      // layer j holds this much travel
  const double travel_jm1 = 2 * M_PI * p.rows * (p.r1 + 9 * d) / p.lines;
  CHECK(drum.LayerAt(-0.5 * travel_j) == 10);
  CHECK(drum.LayerAt(-1.01 * travel_j) == 11);
  CHECK(drum.LayerAt(0.5 * travel_jm1) == 9);
  CHECK(drum.LayerAt(1.01 * travel_jm1) == 8);
  CHECK(drum.LayerAt(1e6) == 0);  // the bare drum is the floor
  // (3.6)–(3.8) at x = 2 m.
  const DrumState<double> s = drum.At(2.0);
  CHECK(s.m_cable == Approx(1000 + 6 * 2 * 1));
  CHECK(s.m_cylinder == Approx(500 - 6 * 2 * 1));
  CHECK(s.inertia == Approx(0.5 * s.m_cylinder * (s.radius * s.radius + 0.32 * 0.32) + 200 * 1.44));
}

TEST_CASE("(5.43)-(5.44) equivalent mass M and alpha = Kf/M over 0..300 pipes", "[model][hoist]") {
  const RigParams p = FieldRig();
  const auto m_of = [&](double pipes) {
    const VerticalMotion<double> vm(MakeHookParams<double>(p, pipes), MakeDrumParams<double>(p));
    return vm.LoadAt(0.0).equivalent_mass;
  };
  // Thesis: 9.328e4 <= M <= 3.933e5; the 0.17 % difference at 0 pipes is discussed in docs/models.md.
  CHECK(m_of(0) == Approx(9.328e4).epsilon(5e-3));
  CHECK(m_of(300) == Approx(3.933e5).epsilon(5e-3));
  CHECK(p.mud_friction / m_of(0) == Approx(2.144e-4).epsilon(5e-3));
  CHECK(p.mud_friction / m_of(300) == Approx(5.0852e-5).epsilon(5e-3));
}

TEST_CASE("(10.3) prototype static motor torque 0.6391 N.m for a 100 kg hook", "[model][prototype]") {
  const RigParams p = PrototypeRig();
  // The thesis's hand computation with r = 0.057 m.
  CHECK(StaticMotorTorque(100 * 9.81, 0.057, p.lines, p.rg) == Approx(0.6391).epsilon(1e-4));
  // The model: r = R1 + 2rc = 0.0574 m at x = 0, and no cable mass so the load is the 100 kg hook.
  RigParams q = p;
  q.m_cable0 = 0;
  const HoistPlant<double> hoist = MakeHoistPlant<double>(q, 0);
  // 0.0574/0.057: the thesis rounds r, which accounts for the 0.70 % difference.
  CHECK(hoist.StaticMotorTorque(0.0, 0.0) == Approx(0.6391 * 0.0574 / 0.057).epsilon(1e-4));
  CHECK(hoist.StaticMotorTorque(0.0, 0.0) == Approx(0.6391).epsilon(8e-3));
}

TEST_CASE("(3.16)-(3.17) and (10.4) WOB from the deadline load cell", "[model][hoist]") {
  const double e = HoistingEfficiency(0.9615, 6);
  // Off bottom the deadline carries Ws/(1 + 1/E); on bottom a WOB W unloads n/E·Fd by W.
  const double ws = 2.0e6, w = 5.0e4;
  const double fd_off = ws / (1.0 + 1.0 / e);
  CHECK(SubmergedWeightFromDeadline(fd_off, e) == Approx(ws));
  const double fd_on = (ws - w) * e / 6.0;  // static, v = 0: n·Ff... via (3.16) inverted
  CHECK(WobFromDeadline(ws, fd_on, e, 6.0, 20.0, 0.0) == Approx(w));
  CHECK(PrototypeWobFromDeadline(981.0, 400.0, 1.0) == Approx(181.0));
  CHECK(PrototypeDrillingWob(981.0, 0.981, 2.0, 0.1, 0.0, 400.0) == Approx(981.0 + 0.981 * 2 * 0.1 - 800.0));
}

TEST_CASE("(3.19) hoist at rest stays at rest with the static torque", "[model][hoist]") {
  const HoistPlant<double> hoist = MakeHoistPlant<double>(FieldRig(), 100);
  HoistPlant<double>::State x = hoist.RestingState(-3.0, 0.0), xdot;
  const HoistInput<double> u{x[0], 0.0, 0.0};
  hoist.CalcDerivatives(x, u, xdot);
  CHECK(std::abs(xdot[3]) < 1e-12);
  CHECK(std::abs(xdot[1]) < 1e-6);
}

TEST_CASE("hoist derivatives with Jet agree with central differences", "[model][hoist][jet]") {
  const RigParams p = FieldRig();
  auto f = [&p](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const HoistPlant<S> hoist = MakeHoistPlant<S>(p, 50);
    typename HoistPlant<S>::State x, xdot;
    x << in[0], in[1], in[2], in[3];
    hoist.CalcDerivatives(x, HoistInput<S>{in[4], in[5], in[6]}, xdot);
    return std::vector<S>(xdot.data(), xdot.data() + 4);
  };
  // A point inside one drum layer (x = −1 m) and with the actuator unsaturated.
  testing::CheckJetAgainstCentralDifferences<7>(f, {3.0e4, 10.0, -1.0, 0.3, 3.2e4, 1.0e4, 2.0e3});
}

}  // namespace
}  // namespace derrick::model
