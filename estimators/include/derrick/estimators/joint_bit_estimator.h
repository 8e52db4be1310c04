#pragma once

// Beyond the thesis (issue 6, item 3): one extended Kalman filter that tracks the string's state
// and the rock stiffness together from surface data, instead of (7.9) followed by (7.13).
//
// Augmented state z = [x (the 2n + 2 string states), ε]. The bit torque is not an unknown
// disturbance here but the drag-bit model (3.25) of the state, Tb = ½·Rb²·d·ε with d = 2π·v/ωb,
//
//   ẋ = A·x + B·Tm − e_bit·π·Rb²·v·ε/ωb,    ε̇ = w_ε (a random walk),
//   y = [φr, ωr, W],  W = Rb·ξ·ε·d = 2π·Rb·ξ·v·ε/ωb,
//
// with the measured weight on bit as the third output: the thesis's estimator (7.14) uses W too,
// but only after the bit speed has been estimated without it. Each step, in substeps that keep
// h·|λ| < 2: the prediction of z by sim::Rk4 (the library's RK4) and of the transition matrix Φ
// (the 4th-order Taylor polynomial of h·J, the same order), and P⁻ = Φ·P·Φᵀ + Q·h; then the
// update in Joseph form. While |ω̂b| < min_bit_speed or v ≤ 0 (no cut) the bit term and the W
// measurement are dropped: ε is then unobservable and held. (The model is DragBitString, the step
// DragBitKalmanStep, which the moving-horizon estimator shares for its arrival cost.)
// Dense O((2n + 3)³) per step: meant for the orders of the thesis (4 … ~30), not for order 200.
//
// Ownership: the estimator keeps its own copy of the ObserverModel, which may be destroyed or
// changed after construction.
//
// Scalar: double only, unlike BasicLuenbergerObserver. A Jet version would carry its derivatives
// through the covariance recursion (dense (2n + 3)³ products and an inverse per step, each N times
// dearer with N derivatives), and no caller differentiates the filter: it is tuned by its noise
// variances, by hand.

#include <Eigen/Dense>

#include "derrick/estimators/drag_bit_kalman_step.h"
#include "derrick/estimators/drag_bit_string.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/estimators/rock_stiffness_estimator.h"
#include "derrick/sim/rk4.h"

namespace derrick::estimators {

class JointBitEstimator final {
 public:
  /// bit: Rb, ξ and min_bit_speed (γ is not used: the filter's gain replaces it).
  /// initial: the first estimate of x; initial_stiffness and its variance start ε. Throws
  /// InputError for a wrong size, a value that is not finite or a variance that is not positive.
  JointBitEstimator(const ObserverModel& model, const DragBitLaw& bit, const JointEstimatorNoise& noise,
                    Eigen::VectorXd initial, double initial_stiffness, double initial_stiffness_variance);

  /// One step of dt with Tm, v (m/s) held and the measurements φr, ωr, W at the end of it.
  void Step(double dt, double motor_torque, double rop, double phi_r, double omega_r, double wob);

  double bit_speed() const { return z_(ns_ - 1); }
  double rock_stiffness() const { return z_(ns_); }
  /// The estimate z = [x, ε].
  const Eigen::VectorXd& state() const { return z_; }
  /// T̂ = π·Rb²·v·ε̂/ω̂b (7.15) with the filter's own estimates (or Rb·W/(2ξ) while the bit sticks).
  double TorqueOnBit(double wob, double rop) const;
  const Eigen::MatrixXd& covariance() const { return p_; }

 private:
  DragBitString<double> f_;
  sim::Rk4<DragBitString<double>> rk4_;
  DragBitKalmanStep kalman_;
  int ns_;
  Eigen::VectorXd z_;
  Eigen::MatrixXd p_;
};

}  // namespace derrick::estimators
