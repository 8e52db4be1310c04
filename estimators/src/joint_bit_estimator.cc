#include "derrick/estimators/joint_bit_estimator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "derrick/estimators/observer_gains.h"
#include "derrick/input_error.h"

namespace derrick::estimators {

JointBitEstimator::JointBitEstimator(const ObserverModel& model, const RockStiffnessParams& bit,
                                     const JointEstimatorNoise& noise, Eigen::VectorXd initial, double initial_stiffness,
                                     double initial_stiffness_variance)
    : f_{model, bit}, rk4_(model.num_states() + 1), ns_(model.num_states()) {
  if (initial.size() != ns_ || !initial.allFinite() || !std::isfinite(initial_stiffness) ||
      !(initial_stiffness_variance > 0.0)) {
    throw InputError("joint estimator: the initial state must have " + std::to_string(ns_) +
                     " finite values and the stiffness variance must be positive");
  }
  if (!(noise.stiffness_variance > 0.0) || !(noise.angle_measurement > 0.0) || !(noise.speed_measurement > 0.0) ||
      !(noise.wob_measurement > 0.0)) {
    throw InputError("joint estimator: the noise variances must be positive");
  }
  static_cast<void>(RockStiffnessEstimator{bit, initial_stiffness});  // validates Rb, ξ, min_bit_speed
  z_.resize(ns_ + 1);
  z_ << initial, initial_stiffness;
  q_ = Eigen::MatrixXd::Zero(ns_ + 1, ns_ + 1);
  q_.topLeftCorner(ns_, ns_) = TorqueProcessNoise(model, noise.torque_variance, noise.angle_variance);
  q_(ns_, ns_) = noise.stiffness_variance;
  p_ = Eigen::MatrixXd::Identity(ns_ + 1, ns_ + 1);
  p_(ns_, ns_) = initial_stiffness_variance;
  r_ = Eigen::Vector3d(noise.angle_measurement, noise.speed_measurement, noise.wob_measurement).asDiagonal();
  fastest_ = Eigen::EigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(model.a), false).eigenvalues().cwiseAbs().maxCoeff();
}

bool JointBitEstimator::Prediction::Cutting(double rop, double wb) const {
  return rop > 0.0 && std::abs(wb) >= bit.min_bit_speed;
}

void JointBitEstimator::Prediction::CalcDerivatives(const State& z, const Input& u, State& dz) const {
  const int ns = model.num_states();
  dz.head(ns) = model.a * z.head(ns) + model.b * u.motor_torque;
  const double wb = z(ns - 1);
  if (Cutting(u.rop, wb)) {
    dz.head(ns) -= model.e_bit * (std::numbers::pi * bit.bit_radius * bit.bit_radius * u.rop * z(ns) / wb);
  }
  dz(ns) = 0.0;
}

Eigen::MatrixXd JointBitEstimator::Prediction::Jacobian(const State& z, double rop) const {
  const int ns = model.num_states();
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(ns + 1, ns + 1);
  j.topLeftCorner(ns, ns) = Eigen::MatrixXd(model.a);
  const double wb = z(ns - 1);
  if (Cutting(rop, wb)) {
    const double c = std::numbers::pi * bit.bit_radius * bit.bit_radius * rop;
    // −e_bit·c·ε/ωb: ∂/∂ωb = +e_bit·c·ε/ωb², ∂/∂ε = −e_bit·c/ωb.
    j.block(0, ns - 1, ns, 1) += model.e_bit * (c * z(ns) / (wb * wb));
    j.block(0, ns, ns, 1) = -model.e_bit * (c / wb);
  }
  return j;
}

void JointBitEstimator::Step(double dt, double tm, double rop, double phi, double omega, double wob) {
  // Prediction, in substeps short enough for RK4 on the fastest mode (h·|λ| ≤ 2).
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt * fastest_ / 2.0)));
  const double h = dt / substeps;
  const int n = ns_ + 1;
  for (int s = 0; s < substeps; ++s) {
    // Φ from the Jacobian at the start of the substep, before rk4_ moves z_.
    const Eigen::MatrixXd hj = h * f_.Jacobian(z_, rop);
    Eigen::MatrixXd phi_t = Eigen::MatrixXd::Identity(n, n), term = Eigen::MatrixXd::Identity(n, n);
    for (int k = 1; k <= 4; ++k) {
      term = term * hj / static_cast<double>(k);
      phi_t += term;
    }
    rk4_.Step(f_, Prediction::Input{tm, rop}, h, z_);
    p_ = phi_t * p_ * phi_t.transpose() + q_ * h;
  }
  // Update with φr, ωr, and W while the bit cuts.
  const RockStiffnessParams& bit = f_.bit;
  const double wb = z_(ns_ - 1);
  const bool cutting = f_.Cutting(rop, wb);
  const int m = cutting ? 3 : 2;
  Eigen::MatrixXd hm = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd innovation(m);
  hm(0, 0) = 1.0;
  hm(1, 1) = 1.0;
  innovation(0) = phi - z_(0);
  innovation(1) = omega - z_(1);
  if (cutting) {
    const double c = 2.0 * std::numbers::pi * bit.bit_radius * bit.xi * rop;
    hm(2, ns_ - 1) = -c * z_(ns_) / (wb * wb);
    hm(2, ns_) = c / wb;
    innovation(2) = wob - c * z_(ns_) / wb;
  }
  const Eigen::MatrixXd s = hm * p_ * hm.transpose() + r_.topLeftCorner(m, m);
  const Eigen::MatrixXd k = p_ * hm.transpose() * s.inverse();
  z_ += k * innovation;
  const Eigen::MatrixXd ikh = Eigen::MatrixXd::Identity(n, n) - k * hm;
  p_ = ikh * p_ * ikh.transpose() + k * r_.topLeftCorner(m, m) * k.transpose();
}

double JointBitEstimator::TorqueOnBit(double wob, double rop) const {
  const RockStiffnessParams& bit = f_.bit;
  const double wb = bit_speed();
  if (!f_.Cutting(rop, wb)) return bit.bit_radius * wob / (2.0 * bit.xi);
  return std::numbers::pi * bit.bit_radius * bit.bit_radius * rop * rock_stiffness() / wb;
}

}  // namespace derrick::estimators
