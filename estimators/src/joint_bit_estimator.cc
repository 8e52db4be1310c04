#include "derrick/estimators/joint_bit_estimator.h"

#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::estimators {

JointBitEstimator::JointBitEstimator(const ObserverModel& model, const DragBitLaw& bit,
                                     const JointEstimatorNoise& noise, Eigen::VectorXd initial, double initial_stiffness,
                                     double initial_stiffness_variance)
    : f_(model, bit), rk4_(model.num_states() + 1), kalman_(model, noise), ns_(model.num_states()) {
  if (initial.size() != ns_ || !initial.allFinite() || !std::isfinite(initial_stiffness) ||
      !(initial_stiffness_variance > 0.0)) {
    throw InputError("joint estimator: the initial state must have " + std::to_string(ns_) +
                     " finite values and the stiffness variance must be positive");
  }
  ValidateDragBitLaw(bit, initial_stiffness);
  z_.resize(ns_ + 1);
  z_ << initial, initial_stiffness;
  p_ = Eigen::MatrixXd::Identity(ns_ + 1, ns_ + 1);
  p_(ns_, ns_) = initial_stiffness_variance;
}

void JointBitEstimator::Step(double dt, double tm, double rop, double phi, double omega, double wob) {
  kalman_.Predict(f_, rk4_, dt, tm, rop, z_, p_);
  kalman_.Update(f_.bit, rop, phi, omega, wob, z_, p_);
}

double JointBitEstimator::TorqueOnBit(double wob, double rop) const {
  return DragBitTorque(f_.bit, wob, rop, bit_speed(), rock_stiffness());
}

}  // namespace derrick::estimators
