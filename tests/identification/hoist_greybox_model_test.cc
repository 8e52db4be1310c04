#include "derrick/identification/hoist_greybox_model.h"

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/greybox_fit.h"
#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"

namespace derrick::identification {
namespace {

// The prototype's hoist (Appendix A, chapter 10) with 100 kg on the hook and some mud friction,
// driven open loop by a multisine about its holding torque, from rest 3 ft up.
struct Experiment {
  model::RigParams rig;
  GreyBoxRecord record;
  double holding = 0;
};

Experiment Prototype(double m_top, double friction, double noise, unsigned seed) {
  Experiment e;
  e.rig = model::PrototypeRig();
  e.rig.m_top = m_top;
  e.rig.mud_friction = friction;
  const model::HoistPlant<double> plant = model::MakeHoistPlant<double>(e.rig, 0.0);
  const double x0 = -0.9144;
  e.holding = plant.StaticMotorTorque(x0, 0.0);
  GreyBoxRecord& r = e.record;
  r.name = "prototype";
  r.sample_time = 0.01;
  const int n = 600;
  r.inputs.assign(3, std::vector<double>(n, 0.0));
  for (int k = 0; k < n; ++k) {
    const double t = 0.01 * k;
    r.inputs[0][k] = e.holding * (1.0 + 0.02 * std::sin(2.0 * t) + 0.015 * std::sin(5.0 * t + 1.0));
  }
  r.outputs.assign(3, {});
  const auto x = plant.RestingState(x0, 0.0);
  r.initial_state = {x[0], x[1], x[2], x[3]};
  const auto model = MakeHoistGreyBoxModel(e.rig, 0.0, false, {"m_top", "mud_friction"});
  r.outputs[1] = SimulateGreyBox(*model, {m_top, friction}, r, r.initial_state, 4)[1];
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  for (double& v : r.outputs[1]) v += gauss(rng);
  return e;
}

TEST_CASE("the hoist's hook mass and mud friction are recovered from its own noisy response") {
  const double sigma = 2e-3;  // m/s
  Experiment e = Prototype(100.0, 30.0, sigma, 7);
  // The job's start: the prototype's nominal rig, wrong by 30 % and 50 %; the holding torque
  // (the actuator's initial state) fitted with them.
  model::RigParams nominal = e.rig;
  nominal.m_top = 70.0;
  nominal.mud_friction = 15.0;
  const auto model = MakeHoistGreyBoxModel(nominal, 0.0, false, {"m_top", "mud_friction"});
  e.record.initial_state[0] = NAN;
  e.record.initial_state[1] = NAN;
  GreyBoxFitSpec spec;
  spec.parameters = {{"m_top", 70.0, 1.0, 1000.0, 10.0}, {"mud_friction", 15.0, 0.0, 1000.0, 10.0}};
  spec.free = {true, true};
  spec.output_weights = {NAN, 1.0 / sigma, NAN};
  spec.initial_state_bounds = {{"drawworks_torque", 0.7 * e.holding, 0.0, 10 * e.holding, std::abs(e.holding)},
                               {"drawworks_torque_rate", 0.0, -1e6, 1e6, 10.0},
                               {},
                               {}};
  spec.substeps = 4;
  const GreyBoxFit fit = FitGreyBox(*model, {e.record}, spec);
  INFO(fit.OneLine());
  REQUIRE(fit.converged());
  const auto& u = fit.uncertainty;
  CHECK(std::abs(fit.parameters[0] - 100.0) <= 3.0 * u.standard_deviations[0]);
  CHECK(std::abs(fit.parameters[1] - 30.0) <= 3.0 * u.standard_deviations[1]);
  CHECK(u.standard_deviations[0] < 5.0);  // the data determine the mass to a few kg
  CHECK(u.residual_variance == Approx(1.0).epsilon(0.25));  // the weight was the true noise
  // The actuator's initial torque shows only in its first milliseconds (wn = 300 rad/s): weakly
  // determined, and within its own interval.
  REQUIRE(u.names[2] == "prototype.drawworks_torque(0)");
  CHECK(std::abs(fit.initial_states[0][0] - e.holding) <= 3.0 * u.standard_deviations[2]);
}

TEST_CASE("the hoist grey-box model refuses a key that is no rig parameter") {
  CHECK_THROWS_AS(MakeHoistGreyBoxModel(model::PrototypeRig(), 0.0, false, {"hook_colour"}), InputError);
  CHECK_THROWS_AS(MakeHoistGreyBoxModel(model::PrototypeRig(), 0.0, false, {"m_top", "m_top"}), InputError);
}

}  // namespace
}  // namespace derrick::identification
