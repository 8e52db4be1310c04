#include "derrick/identification/rig_plant_greybox_model.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/greybox_fit.h"
#include "derrick/input_error.h"
#include "derrick/model/drilling_plant.h"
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
  INFO("holding torque " << e.holding << " N.m, its sigma " << u.standard_deviations[2]);
  // Weakly, but determined: one sigma is smaller than the torque itself (0.30 of 0.65 N.m here), so
  // the interval check above is not passed by an unbounded sigma.
  CHECK(u.standard_deviations[2] < std::abs(e.holding));
}

// The field rig's rotary system (top drive, 100 pipes as one element, the bit off bottom: rock
// stiffness 0, so no weight and no bit friction), driven by a multisine top-drive torque from a
// start with the bit 2 rad/s slower than the top: the torsional mode rings and the string's
// stiffness shows in its frequency.
TEST_CASE("the torsional plant's pipe shear modulus and bit damping are recovered from its noisy speeds") {
  model::RigParams truth = model::FieldRig();
  RigPlantOptions o;
  o.pipes = 100;
  o.ideal_actuators = true;
  const auto model_truth = MakeRigPlantGreyBoxModel(RigPlantKind::kTorsional, truth, o, {"shear_modulus", "c_bit"});
  const GreyBoxSignature& sig = model_truth->signature();
  REQUIRE(sig.inputs[0].name == "motor_command");
  REQUIRE(sig.outputs[0].name == "top_drive_speed");
  REQUIRE(sig.outputs[1].name == "bit_speed");
  REQUIRE(model_truth->num_states() == 6);  // actuator torque and rate, the top's and the bit's angle and speed
  GreyBoxRecord r;
  r.name = "field";
  r.sample_time = 0.01;
  const int n = 2000;
  r.inputs.assign(4, std::vector<double>(n, 0.0));
  for (int k = 0; k < n; ++k) {
    const double t = 0.01 * k;
    r.inputs[0][k] = 2.6 + 300.0 * std::sin(2.0 * t) + 200.0 * std::sin(5.3 * t + 1.0);  // N.m
  }
  r.outputs.assign(sig.outputs.size(), {});
  r.initial_state = std::vector<double>(6, 0.0);
  r.initial_state[3] = 10.0;  // the top at 10 rad/s
  r.initial_state[5] = 8.0;   // the bit at 8 rad/s
  const double g_true = truth.shear_modulus, cb_true = truth.c_bit;
  const auto y = SimulateGreyBox(*model_truth, {g_true, cb_true}, r, r.initial_state, 4);
  const double sigma = 0.01;  // rad/s
  std::mt19937_64 rng(11);
  std::normal_distribution<double> gauss(0.0, sigma);
  for (int j : {0, 1}) {
    r.outputs[j] = y[j];
    for (double& v : r.outputs[j]) v += gauss(rng);
  }
  double slowest_bit = INFINITY;
  for (double v : y[1]) slowest_bit = std::min(slowest_bit, v);
  REQUIRE(slowest_bit > 1.0);  // sliding throughout: the simulation is smooth in the parameters

  GreyBoxFitSpec spec;
  spec.parameters = {{"shear_modulus", 0.7 * g_true, 1e9, 1e12, 1e10}, {"c_bit", 0.1, 0.0, 100.0, 0.1}};
  spec.free = {true, true};
  spec.output_weights = std::vector<double>(sig.outputs.size(), NAN);
  spec.output_weights[0] = spec.output_weights[1] = 1.0 / sigma;
  spec.substeps = 4;
  const GreyBoxFit fit = FitGreyBox(*model_truth, {r}, spec);
  INFO(fit.OneLine());
  REQUIRE(fit.converged());
  const auto& u = fit.uncertainty;
  CHECK(std::abs(fit.parameters[0] - g_true) <= 3.0 * u.standard_deviations[0]);
  CHECK(std::abs(fit.parameters[1] - cb_true) <= 3.0 * u.standard_deviations[1]);
  CHECK(u.standard_deviations[0] < 0.02 * g_true);  // the ringing fixes the stiffness (measured 0.75 %)
  CHECK(u.residual_variance == Approx(1.0).epsilon(0.25));  // the weights were the true noise
}

TEST_CASE("the drilling plant's grey-box model is the hoist and the string joined at the bit") {
  const model::RigParams rig = model::FieldRig();
  RigPlantOptions o;
  o.pipes = 20;
  o.elements = 2;
  const auto m = MakeRigPlantGreyBoxModel(RigPlantKind::kDrilling, rig, o, {"m_top", "mu_coulomb_bit"});
  const GreyBoxSignature& sig = m->signature();
  CHECK(m->num_states() == 2 * 2 + 8);
  CHECK(m->num_inputs() == 5);
  CHECK(sig.outputs[7].name == "wob");
  // Its right-hand side is DrillingPlant's at the rig's own values.
  const model::DrillingPlant<double> plant = model::MakeDrillingPlant<double>(rig, model::StringOptions{20, 2}, {});
  model::DrillingPlant<double>::State x(12), dx(12);
  for (int i = 0; i < 12; ++i) x[i] = 0.1 * (i + 1);
  x[2] = 1000.0;  // the hook 1 km down
  const model::DrillingInput<double> in{5.0e3, 2.0e3, 60e6, 0.0, 0.0};
  plant.CalcDerivatives(x, in, dx);
  std::vector<double> xv(x.data(), x.data() + 12), dxv(12), u = {5.0e3, 2.0e3, 60e6, 0.0, 0.0};
  m->Derivatives(xv.data(), u.data(), std::vector<double>{rig.m_top, rig.mu_coulomb_bit}.data(), dxv.data());
  for (int i = 0; i < 12; ++i) CHECK(dxv[i] == dx[i]);
  // And its Jets carry d/dm_top: the hook's acceleration falls with the mass it moves.
  using Jet = GreyBoxModel::Jet;
  std::vector<Jet> xj(12), pj = {Jet(rig.m_top, 0), Jet(rig.mu_coulomb_bit, 1)}, dj(12);
  for (int i = 0; i < 12; ++i) xj[i] = Jet(xv[i]);
  m->Derivatives(xj.data(), u.data(), pj.data(), dj.data());
  const double h = 1e-5 * rig.m_top;
  std::vector<double> up(12), dn(12);
  m->Derivatives(xv.data(), u.data(), std::vector<double>{rig.m_top + h, rig.mu_coulomb_bit}.data(), up.data());
  m->Derivatives(xv.data(), u.data(), std::vector<double>{rig.m_top - h, rig.mu_coulomb_bit}.data(), dn.data());
  CHECK(dj[3].v[0] == Approx((up[3] - dn[3]) / (2 * h)).epsilon(1e-6));
}

TEST_CASE("the rig-plant grey-box models refuse a key that is no rig parameter") {
  CHECK_THROWS_AS(MakeRigPlantGreyBoxModel(RigPlantKind::kTorsional, model::FieldRig(), {}, {"hook_colour"}), InputError);
  RigPlantOptions o;
  o.elements = 0;
  CHECK_THROWS_AS(MakeRigPlantGreyBoxModel(RigPlantKind::kDrilling, model::FieldRig(), o, {}), InputError);
  CHECK_THROWS_AS(ParseRigPlantKind("tower"), InputError);
}

TEST_CASE("the hoist grey-box model refuses a key that is no rig parameter") {
  CHECK_THROWS_AS(MakeHoistGreyBoxModel(model::PrototypeRig(), 0.0, false, {"hook_colour"}), InputError);
  CHECK_THROWS_AS(MakeHoistGreyBoxModel(model::PrototypeRig(), 0.0, false, {"m_top", "m_top"}), InputError);
}

}  // namespace
}  // namespace derrick::identification
