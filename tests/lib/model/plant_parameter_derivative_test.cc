// The scalar contract of the plant parameters (issue 14, item 2): a rig's constants in any scalar,
// so a simulation is differentiated with respect to a plant parameter by Jets. The reference is
// central differences of the same simulation in double (tests/support/jet_check.h).

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "support/jet_check.h"

namespace derrick::model {
namespace {

// The plant's inputs held as set: the derivative is that of the plant alone, not of a controller.
// The plant contract holds in the scalar the derivatives need, not only in double.
static_assert(sim::ContinuousPlant<HoistPlant<ceres::Jet<double, 3>>>);
static_assert(sim::ContinuousPlant<TorsionalPlant<ceres::Jet<double, 3>, 1>>);
static_assert(!sim::ContinuousPlant<RigParams>);

struct HeldInputs {
  template <class Input>
  void Exogenous(int64_t, double, Input&) {}
  template <class State, class Input>
  void Sample(int64_t, double, const State&, Input&) {}
  template <class State, class Input>
  void Log(int64_t, double, const State&, const Input&) {}
};

TEST_CASE("cast<U>() carries every field of RigParamTable() and the envelope", "[model][scalar]") {
  RigParams p = FieldRig();
  double value = 1.25;
  for (const RigParamEntry& e : RigParamTable()) p.*(e.member) = (value += 1.0);
  p.top_travel_limit = -3.5;
  p.name = "distinct";
  const RigParams round_trip = p.cast<ceres::Jet<double, 2>>().cast<double>();
  for (const RigParamEntry& e : RigParamTable()) {
    INFO(e.key);
    CHECK(round_trip.*(e.member) == p.*(e.member));
  }
  CHECK(round_trip.top_travel_limit == -3.5);
  CHECK(round_trip.name == "distinct");
  // Every field is in the zip list once: the table's keys plus the one that is not overridable.
  int fields = 0;
  ZipRigFields(p, p, [&](const double&, const double&) { ++fields; });
  CHECK(fields == static_cast<int>(RigParamTable().size()) + 1);
}

TEST_CASE("(3.19) the hook's position and speed differentiated by the hook mass, mud friction and gear ratio",
          "[model][scalar][hoist]") {
  // 100 pipes lowered from rest with 95 % of the holding torque: the load accelerates down against
  // the mud friction (3.14) for 0.5 s. Outputs x(0.5 s), v(0.5 s).
  auto final_state = [](const auto& theta) {
    using S = typename std::decay_t<decltype(theta)>::value_type;
    BasicRigParams<S> rig = FieldRig().cast<S>();
    rig.m_top = theta[0];
    rig.mud_friction = theta[1];
    rig.rg = theta[2];
    const HoistPlant<S> plant = MakeHoistPlant<S>(rig, 100, /*ideal_actuator=*/true);
    const HoistPlant<double> nominal = MakeHoistPlant<double>(FieldRig(), 100, true);
    typename HoistPlant<S>::State x = plant.RestingState(S(0.0), S(0.0));
    x[0] = S(0.0);  // the ideal actuator has no torque state to hold
    typename HoistPlant<S>::Input u{S(0.95 * nominal.StaticMotorTorque(0.0, 0.0)), S(0.0), S(0.0)};
    HeldInputs loop;
    sim::Simulate(plant, sim::MakeClock(1e-3, 0.5, 1e-3, 1e-3, "test"), loop, x, u);
    return std::vector<S>{x[2], x[3]};
  };
  const RigParams field = FieldRig();
  // Non-trivial derivatives: a heavier hook falls further, more friction less.
  using Jet = ceres::Jet<double, 3>;
  const std::vector<Jet> y = final_state(std::vector<Jet>{Jet(field.m_top, 0), Jet(field.mud_friction, 1), Jet(field.rg, 2)});
  CHECK(y[0].a > 0.0);
  CHECK(y[0].v[0] > 0.0);
  CHECK(y[0].v[1] < 0.0);
  testing::CheckJetAgainstCentralDifferences<3>(final_state, {field.m_top, field.mud_friction, field.rg}, 1e-6);
}

TEST_CASE("(3.43)-(3.62) the bit speed differentiated by the string stiffness and the bit's friction coefficients",
          "[model][scalar][torsional]") {
  // Two lumps, the top drive driven with a constant torque, the bit on bottom in rock (3.22): the
  // bit slips from t = 0 on (its speed stays above the stick band Dw), so the response is smooth
  // in k, μcb and μsb. Outputs ωr, ωb and φb at t = 3 s.
  auto final_state = [](const auto& theta) {
    using S = typename std::decay_t<decltype(theta)>::value_type;
    BasicRigParams<S> rig = FieldRig().cast<S>();
    rig.k_table = theta[0];  // the stiffness K of (3.47) in the thesis convention
    rig.mu_coulomb_bit = theta[1];
    rig.shear_modulus = theta[2];
    StringOptions o;
    o.pipes = 100;
    o.elements = 1;
    const auto plant = MakeTorsionalPlant<S, 1>(rig, o, BitEndOptions{}, /*ideal_actuator=*/true);
    typename TorsionalPlant<S, 1>::State x = TorsionalPlant<S, 1>::State::Zero();
    x[3] = x[5] = S(5.0);  // both lumps already turning at 5 rad/s
    typename TorsionalPlant<S, 1>::Input u{S(9000.0), S(0.002), S(5e6), S(0.0), BitContact::kOnBottom};
    HeldInputs loop;
    sim::Simulate(plant, sim::MakeClock(1e-3, 3.0, 1e-3, 1e-3, "test"), loop, x, u);
    return std::vector<S>{x[3], x[5], x[4]};
  };
  const RigParams field = FieldRig();
  using Jet = ceres::Jet<double, 3>;
  const std::vector<Jet> y =
      final_state(std::vector<Jet>{Jet(field.k_table, 0), Jet(field.mu_coulomb_bit, 1), Jet(field.shear_modulus, 2)});
  INFO("bit speed " << y[1].a << " rad/s, d/dk " << y[1].v[0] << ", d/dmu_cb " << y[1].v[1]);
  CHECK(y[1].a > 0.1);
  CHECK(y[1].v[1] != 0.0);
  testing::CheckJetAgainstCentralDifferences<3>(final_state, {field.k_table, field.mu_coulomb_bit, field.shear_modulus},
                                                1e-6);
}

}  // namespace
}  // namespace derrick::model
