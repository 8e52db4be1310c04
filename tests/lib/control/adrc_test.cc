// 5.1.2 ADRC (5.1)–(5.29) with the gains of Appendices B and C, on the field hoist and string.

#include "derrick/control/adrc.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/control/controller_presets.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "support/jet_check.h"
#include "support/speed_loop.h"

namespace derrick::control {
namespace {

using model::FieldRig;

using testing::RunSpeedLoop;
using testing::ShapedReference;
using testing::Trace;

TEST_CASE("(5.2), (3.19): VerticalInputGain = -n*RG/(r*M) is the plant's dv/dtau", "[control][adrc]") {
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x = plant.RestingState(0.0, 0.0);
  P::State xd_plus, xd_minus;
  const double d_tau = 10.0;
  plant.CalcDerivatives(x, P::Input{x[0] + d_tau, 0.0, 0.0}, xd_plus);
  plant.CalcDerivatives(x, P::Input{x[0] - d_tau, 0.0, 0.0}, xd_minus);
  // The ideal actuator passes the command through, and v̇ is affine in the torque.
  CHECK(VerticalInputGain(plant) == Approx((xd_plus[3] - xd_minus[3]) / (2 * d_tau)).epsilon(1e-10));
  // 1/M of (5.2) per newton at the hook, times the hook force per motor torque n·RG/r (3.2), (3.19).
  const model::HookLoad<double> load = plant.motion().LoadAt(0.0);
  CHECK(VerticalInputGain(plant) * load.equivalent_mass == Approx(-6.0 * 10.0 / load.drum.radius));
}

// The vertical requirements of section 5.2: rise < 0.3 s, settling < 1 s, overshoot < 1 %.
// Settling criterion: within ±2 % of the final value. Reference: 0.1 m/s shaped with ωn = 100 (9.5).
TEST_CASE("5.1.2 ADRC, Appendix B: shaped speed step on the field hoist, observer orders 2-4", "[control][adrc]") {
  struct Case {
    TuningColumn column;
    int order;
    double h;  // < 2/(N·(|D| − 1)): 6.6e-6 s (initial), 4.7e-6 s (optimised); see Adrc
  };
  const Case c = GENERATE(Case{TuningColumn::kInitial, 2, 5e-6}, Case{TuningColumn::kInitial, 3, 5e-6},
                          Case{TuningColumn::kInitial, 4, 5e-6}, Case{TuningColumn::kOptimised, 2, 2e-6});
  INFO("column " << static_cast<int>(c.column) << ", observer order " << c.order << ", h " << c.h);
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, /*ideal_actuator=*/true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(0.0, 0.0);
  AdrcOptions<double> o;
  o.observer_order = c.order;
  Adrc<double> adrc(FieldVerticalAdrc<double>(VerticalInputGain(plant), c.column), c.h, 1e5, o);
  adrc.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);
  const double step = 0.1;
  const Trace tr = RunSpeedLoop(plant, adrc, ShapedReference(step, 100.0), x0, P::Input{x0[0], 0.0, 0.0}, 1.0, c.h, 1e-4);
  CHECK(tr.Overshoot(step) < 0.01 * step);
  CHECK(tr.SettlingTime(step, 0.02) < 1.0);
  CHECK(std::abs(tr.y.back() - step) < 1e-3 * step);
  // The ESO's extended state converges to the lumped f of v̇ = f + b0·u (5.3). At constant speed
  // v̇ = 0, so f̂ = −b0·u, the torque that holds the load; it also absorbs the mismatch of b0 (fixed
  // at x = 0) against the drum layer the hook has reached, so it is not (Ws − Kf·v)/M at x = 0.
  CHECK(adrc.observer().disturbance() == Approx(-adrc.gains().b0 * tr.u.back()).epsilon(1e-4));
}

TEST_CASE("5.1.2 ADRC, Appendix C with b0 = 1: 60 rpm on the torsional plant off bottom", "[control][adrc]") {
  const auto plant = testing::FieldTorsionalTestPlant();
  using P = std::decay_t<decltype(plant)>;
  const double h = 1e-4, omega = 2.0 * M_PI;
  const int order = GENERATE(2, 3, 4);
  INFO("observer order " << order);
  AdrcOptions<double> o;
  o.observer_order = order;
  Adrc<double> adrc(FieldRotationalAdrc<double>(), h, 1e5, o);
  // The rotational requirements of section 5.2: rise < 0.2 s, settling < 0.6 s, overshoot < 1 %.
  // Reference shaped with ωn = 30 rad/s (10–90 % rise 0.11 s).
  const Trace tr = RunSpeedLoop(plant, adrc, ShapedReference(omega, 30.0), P::State::Zero(plant.num_states()),
                                P::Input{0.0, 0.0, 0.0, 0.0, model::BitContact::kOffBottom}, 1.5, h, 1e-4);
  CHECK(tr.Overshoot(omega) < 0.01 * omega);
  CHECK(tr.SettlingTime(omega, 0.02) < 0.6);
  CHECK(std::abs(tr.y.back() - omega) < 1e-3 * omega);
}

TEST_CASE("Adrc: Initialize at rest is bumpless, Reset restarts", "[control][adrc]") {
  const auto plant = model::MakeHoistPlant<double>(FieldRig(), 100, true);
  for (EsoDiscretization d :
       {EsoDiscretization::kZohCurrent, EsoDiscretization::kZohPredictor, EsoDiscretization::kForwardEuler}) {
    AdrcOptions<double> o;
    o.observer_order = 3;
    o.discretization = d;
    Adrc<double> adrc(FieldVerticalAdrc<double>(VerticalInputGain(plant)), 2e-6, 1e5, o);
    const LoopInput<double> in{0.3, 0.3, 0.0, 11264.9};  // steady at 0.3 m/s, holding 11.3 kN·m
    adrc.Initialize(in, 11264.9);
    CHECK(adrc.Update(in) == Approx(11264.9).epsilon(1e-12));
    // The extended state is the one that holds the load: f̂ = −b0·u.
    CHECK(adrc.observer().disturbance() == Approx(-VerticalInputGain(plant) * 11264.9).epsilon(1e-9));
    adrc.Reset();
    CHECK_FALSE(adrc.observer().primed());
  }
}

TEST_CASE("Adrc rejects bad parameters", "[control][adrc]") {
  AdrcGains<double> g = FieldVerticalAdrc<double>(-5e-4);
  CHECK_THROWS_AS(Adrc<double>(g, 0.0, 1e5), InputError);
  CHECK_THROWS_AS(Adrc<double>(g, 1e-5, 0.0), InputError);
  AdrcOptions<double> o;
  o.observer_order = 1;
  CHECK_THROWS_AS(Adrc<double>(g, 1e-5, 1e5, o), InputError);
  g.b0 = 0.0;
  CHECK_THROWS_AS(Adrc<double>(g, 1e-5, 1e5), InputError);
}

TEST_CASE("Adrc with Jet: d(closed loop)/d(P, D, w0, b0) agrees with central differences", "[control][adrc][jet]") {
  // 2 ms of the Appendix B loop on the hoist (h = 5e-6), from rest, on a shaped step that stays
  // below the torque limit.
  auto f = [](const auto& in) {
    using S = typename std::decay_t<decltype(in)>::value_type;
    const auto plant = model::MakeHoistPlant<S>(FieldRig(), 100, true);
    using P = model::HoistPlant<S>;
    AdrcGains<S> g = FieldVerticalAdrc<S>(VerticalInputGain(plant), TuningColumn::kInitial);
    g.pd.p *= in[0];
    g.pd.d *= in[1];
    g.omega0 *= in[2];
    g.b0 *= in[3];
    AdrcOptions<S> o;
    o.observer_order = 3;
    const double h = 5e-6;
    Adrc<S> c(g, h, S(1e5), o);
    typename P::State x = plant.RestingState(S(0.0), S(0.0));
    c.Initialize(LoopInput<S>{S(0.0), S(0.0), S(0.0), x[0]}, x[0]);
    sim::Rk4<P> rk4(4);
    typename P::Input u{x[0], S(0.0), S(0.0)};
    const auto ref = ShapedReference(0.01, 100.0);
    for (int k = 0; k < 400; ++k) {
      double r = 0, rate = 0;
      ref(k * h, r, rate);
      u.motor_command = c.Update(LoopInput<S>{S(r), x[3], S(rate), S(0.0)});
      rk4.Step(plant, u, h, x);
    }
    return std::vector<S>{x[3] * S(1e4), u.motor_command * S(1e-4), c.observer().disturbance()};
  };
  testing::CheckJetAgainstCentralDifferences<4>(f, {1.0, 1.0, 1.0, 1.0}, 1e-5);
}

}  // namespace
}  // namespace derrick::control
