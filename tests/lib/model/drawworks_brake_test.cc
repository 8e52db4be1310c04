// The drawworks brake (drawworks_brake.h; thesis 3.2's power brake, set by the Cat 0 and Cat 2
// brake-only stops of 6.4): a dry friction on the drum in Karnopp's form, checked against (3.19)
// solved by hand.

#include <cmath>

#include <catch2/catch.hpp>

#include "derrick/model/drawworks_brake.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/sim/rk4.h"

namespace derrick::model {
namespace {

// The field hoist with 30 pipes, its motor torque off (power removed) and the brake set to `capacity`.
struct BrakedHoist {
  HoistPlant<double> plant = MakeHoistPlant<double>(FieldRig(), 30, /*ideal_actuator=*/true);
  double x = -20.0;  // m
  HookLoad<double> load = plant.motion().LoadAt(x);
  double lines = plant.motion().hook().lines;
  // The drum torque that holds the hook still, (n/r)·τD = Ws.
  double hold = plant.StaticMotorTorque(x, 0.0) * plant.gear_ratio();

  double Acceleration(double v, double capacity) const {
    HoistPlant<double>::State s;
    s << 0.0, 0.0, x, v;
    HoistPlant<double>::State ds;
    plant.CalcDerivatives(s, HoistInput<double>{0.0, 0.0, 0.0, capacity}, ds);
    return ds[3];
  }
};

TEST_CASE("brake: a slipping brake carries its full capacity against the motion, (3.19) by hand", "[model][brake]") {
  const BrakedHoist h;
  const double kf = h.plant.motion().hook().mud_friction;
  for (double v : {-0.5, 0.3}) {
    const double capacity = 0.5 * h.hold;
    // M·v̇ = Ws − (n/r)·capacity·sign(v) − Kf·v (a brake torque is a drum torque, positive hoists).
    const double expected = (h.load.submerged_weight - h.lines / h.load.drum.radius * capacity * (v > 0 ? 1 : -1) -
                             kf * v) / h.load.equivalent_mass;
    CHECK(h.Acceleration(v, capacity) == Approx(expected).epsilon(1e-12));
  }
  // Released: the hook falls as (3.19) without torque says.
  CHECK(h.Acceleration(0.3, 0.0) == Approx((h.load.submerged_weight - kf * 0.3) / h.load.equivalent_mass).epsilon(1e-12));
}

TEST_CASE("brake: within its capacity it holds the hook at rest, beyond it the load slips at the analytic rate",
          "[model][brake]") {
  const BrakedHoist h;
  // At rest with more capacity than the load needs: no acceleration.
  CHECK(std::abs(h.Acceleration(0.0, 1.5 * h.hold)) < 1e-9);
  // A residual speed inside the stick band decays with kBrakeStickTime.
  const double v = 0.5 * kBrakeStickSpeed;
  CHECK(h.Acceleration(v, 1.5 * h.hold) == Approx(-v / kBrakeStickTime).epsilon(1e-9));
  // Too weak a brake: it carries its capacity and the rest of the weight accelerates the hook down.
  const double weak = 0.8 * h.hold;
  const double expected = (h.load.submerged_weight - h.lines / h.load.drum.radius * weak) / h.load.equivalent_mass;
  CHECK(h.Acceleration(0.0, weak) == Approx(expected).epsilon(1e-12));
  CHECK(expected > 0.0);
}

TEST_CASE("brake: a hook lowering at 0.5 m/s slips to the band, is held to rest, and stays held", "[model][brake]") {
  const BrakedHoist h;
  const double capacity = 2.0 * h.hold, v0 = 0.5;
  // While slipping (down to the band's speed vb) the deceleration is constant but for the mud
  // friction, which only helps: (v0² − vb²)/(2a). Held, the speed decays as vb·exp(−t/τ): vb·τ more.
  const double a = (h.lines / h.load.drum.radius * capacity - h.load.submerged_weight) / h.load.equivalent_mass;
  const double vb = kBrakeStickSpeed;
  const double bound = (v0 * v0 - vb * vb) / (2.0 * a) + vb * kBrakeStickTime;
  HoistPlant<double>::State s;
  s << 0.0, 0.0, h.x, v0;
  const HoistInput<double> u{0.0, 0.0, 0.0, capacity};
  sim::Rk4<HoistPlant<double>> rk4(h.plant.num_states());
  constexpr double kDt = 1e-4;
  for (int k = 0; k < 20000; ++k) rk4.Step(h.plant, u, kDt, s);  // 2 s
  CHECK(s[3] == Approx(0.0).margin(1e-9));
  CHECK(s[2] - h.x > 0.9 * bound);  // the drum's inertia is in M, so the brake cannot stop it much sooner
  CHECK(s[2] - h.x <= bound * (1 + 1e-3));
}

}  // namespace
}  // namespace derrick::model
