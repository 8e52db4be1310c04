// The joint estimators' bit law (estimators/drag_bit_law.h). The thesis's form is (3.25) as the
// joint EKF always had it; the plant's form must be what lib/model's drag bit and bit friction
// compute in the slip phase (the simulated plant is the reference: DragBit::Forces for W,
// BitFriction::Evaluate's total (3.56): cb·ωb and the dry friction (3.60), plus the load BitEnd adds), for both force models and
// with and without the cutting torque; the partials the EKF uses agree with central differences.

#include <cmath>
#include <numbers>

#include "derrick/estimators/drag_bit_string.h"
#include "derrick/input_error.h"
#include "derrick/model/drag_bit.h"
#include "derrick/model/friction.h"
#include "derrick/model/rig_params.h"

#include <catch2/catch.hpp>

namespace derrick::estimators {
namespace {

DragBitLaw PlantLaw(const model::RigParams& p, bool cutting_torque, bool wear_flat) {
  RockStiffnessParams rock;
  rock.bit_radius = p.bit_radius;
  rock.xi = p.xi;
  model::BitEndOptions options;
  options.cutting_torque = cutting_torque;
  options.force_model = wear_flat ? model::BitForceModel::kCuttingAndFriction : model::BitForceModel::kCutting;
  return PlantBitLaw(rock, p, options);
}

TEST_CASE("The plant's bit law is the simulated drag bit and bit friction in the slip phase", "[estimators][bitlaw]") {
  const model::RigParams p;
  const model::BitFriction<double> friction(model::MakeBitFrictionParams<double>(p));
  for (const bool wear_flat : {false, true}) {
    for (const bool cutting_torque : {false, true}) {
      const model::DragBit<double> bit(model::MakeDragBitParams<double>(p), wear_flat
                                                                            ? model::BitForceModel::kCuttingAndFriction
                                                                            : model::BitForceModel::kCutting);
      const DragBitLaw law = PlantLaw(p, cutting_torque, wear_flat);
      for (const double v : {0.0015, 0.0152}) {
        for (const double wb : {-3.0, 0.2, 2.0 * std::numbers::pi, 25.0}) {
          const double eps = 1.7e3;
          const model::BitForces<double> f = bit.Forces(v, wb, eps, model::BitContact::kOnBottom);
          // Slip (|ωb| above the stick band): the dry friction does not depend on the applied torque.
          const model::BitFrictionResult<double> fr = friction.Evaluate(wb, 0.0, f.wob);
          REQUIRE(fr.phase == model::FrictionPhase::kSlip);
          // The plant's whole bit torque: cb·ωb + the dry friction (3.56), and its load.
          const double plant_load = fr.total + (cutting_torque ? f.torque : 0.0);
          INFO("wear flat " << wear_flat << ", cutting torque " << cutting_torque << ", v " << v << ", wb " << wb);
          REQUIRE(DragBitCuts(law, v, wb));
          CHECK(DragBitWeight(law, v, wb, eps) == Approx(f.wob).epsilon(1e-14));
          CHECK(DragBitLoad(law, v, wb, eps) == Approx(plant_load).epsilon(1e-14));
        }
      }
    }
  }
}

TEST_CASE("The thesis's bit law is the cutting terms (3.25) with d = 2 pi v / wb", "[estimators][bitlaw]") {
  RockStiffnessParams rock;
  rock.bit_radius = 0.12;
  rock.xi = 0.6;
  const DragBitLaw law(rock);
  const double v = 0.0152, wb = 5.0, eps = 2e3, d = 2.0 * std::numbers::pi * v / wb;
  CHECK(DragBitWeight(law, v, wb, eps) == Approx(0.12 * 0.6 * eps * d).epsilon(1e-14));
  CHECK(DragBitLoad(law, v, wb, eps) == Approx(0.5 * 0.12 * 0.12 * eps * d).epsilon(1e-14));
  CHECK(DragBitTorque(law, 0.0, v, wb, eps) == Approx(0.5 * 0.12 * 0.12 * eps * d).epsilon(1e-14));
  // Not cutting (v = 0): no law applies and the measured W gives the torque, Rb·W/(2ξ).
  CHECK_FALSE(DragBitCuts(law, 0.0, wb));
  CHECK(DragBitTorque(law, 300.0, 0.0, wb, eps) == Approx(0.12 * 300.0 / 1.2).epsilon(1e-14));
}

TEST_CASE("The bit law's partials agree with central differences, for both forms", "[estimators][bitlaw]") {
  const model::RigParams p;
  RockStiffnessParams rock;
  rock.bit_radius = p.bit_radius;
  rock.xi = p.xi;
  for (const DragBitLaw& law : {DragBitLaw(rock), PlantLaw(p, true, true), PlantLaw(p, false, false)}) {
    for (const double wb : {-4.0, 0.7, 6.0}) {
      const double v = 0.01, eps = 1e3, h = 1e-6;
      const BitTermPartials load = DragBitLoadPartials(law, v, wb, eps);
      const BitTermPartials weight = DragBitWeightPartials(law, v, wb, eps);
      const auto central = [&](auto f, double x, double dx) { return (f(x + dx) - f(x - dx)) / (2.0 * dx); };
      INFO("form " << static_cast<int>(law.form) << ", wb " << wb);
      CHECK(load.bit_speed == Approx(central([&](double w) { return DragBitLoad(law, v, w, eps); }, wb, h)).epsilon(1e-6));
      CHECK(load.stiffness == Approx(central([&](double e) { return DragBitLoad(law, v, wb, e); }, eps, 1e-3)).epsilon(1e-8));
      CHECK(weight.bit_speed ==
            Approx(central([&](double w) { return DragBitWeight(law, v, w, eps); }, wb, h)).epsilon(1e-6));
      CHECK(weight.stiffness ==
            Approx(central([&](double e) { return DragBitWeight(law, v, wb, e); }, eps, 1e-3)).epsilon(1e-8));
    }
  }
}

TEST_CASE("The plant's bit law refuses a shock sub and a min_bit_speed inside the stick band", "[estimators][bitlaw]") {
  const model::RigParams p;
  RockStiffnessParams rock;
  model::BitEndOptions absorber;
  absorber.absorber = true;
  CHECK_THROWS_AS(PlantBitLaw(rock, p, absorber), InputError);
  RockStiffnessParams slow = rock;
  slow.min_bit_speed = 0.5 * p.stick_band;
  CHECK_THROWS_AS(PlantBitLaw(slow, p, model::BitEndOptions{}), InputError);
  CHECK_NOTHROW(PlantBitLaw(rock, p, model::BitEndOptions{}));
}

TEST_CASE("The plant's bit law refuses friction coefficients out of order and a zero min_bit_speed", "[estimators][bitlaw]") {
  const model::RigParams p;
  DragBitLaw law = PlantLaw(p, false, true);
  CHECK_NOTHROW(ValidateDragBitLaw(law, 0.0));
  DragBitLaw crossed = law;
  crossed.mu_coulomb = 2.0 * crossed.mu_static;
  CHECK_THROWS_AS(ValidateDragBitLaw(crossed, 0.0), InputError);
  DragBitLaw negative = law;
  negative.wear_flat = -1e-3;
  CHECK_THROWS_AS(ValidateDragBitLaw(negative, 0.0), InputError);
  DragBitLaw zero_speed = law;
  zero_speed.bit.min_bit_speed = 0.0;
  CHECK_THROWS_AS(ValidateDragBitLaw(zero_speed, 0.0), InputError);
  CHECK_THROWS_AS(ValidateDragBitLaw(law, std::nan("")), InputError);
}

}  // namespace
}  // namespace derrick::estimators
