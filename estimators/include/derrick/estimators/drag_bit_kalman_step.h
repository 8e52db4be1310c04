#pragma once

// One extended-Kalman step of [x, ε] on DragBitString (the prediction of z and P over a sample, and
// the update with φr, ωr and, while the bit cuts, W): the joint EKF's whole step, and the MHE's
// update of its arrival-cost covariance (moving_horizon_estimator.h), so both propagate the same P.

#include <Eigen/Dense>

#include "derrick/estimators/drag_bit_string.h"
#include "derrick/sim/rk4.h"

namespace derrick::estimators {

/// The noise model of the joint estimators: process-noise intensities (per s, continuous time) and
/// measurement variances (per sample). The MHE reads the same numbers as its weights.
struct JointEstimatorNoise {
  double torque_variance = 1e6;       ///< (N·m)² per s on each lump (TorqueProcessNoise's meaning)
  double angle_variance = 1e-8;       ///< rad² per s on the angles
  double stiffness_variance = 1e2;    ///< Pa² per s on ε (how fast the rock may change)
  double angle_measurement = 1e-6;    ///< rad²
  double speed_measurement = 1e-4;    ///< (rad/s)²
  double wob_measurement = 1e6;       ///< N²
};

class DragBitKalmanStep final {
 public:
  /// Q from the noise's torque and angle variances (TorqueProcessNoise) and ε's random walk; R from
  /// its measurement variances. Throws InputError for a variance that is not positive.
  DragBitKalmanStep(const ObserverModel& model, const JointEstimatorNoise& noise);

  /// RK4 substeps per sample of dt: h·|λ| ≤ 2 on the fastest mode of A.
  int Substeps(double dt) const;

  /// z and P over dt with Tm, v held: z by sim::Rk4 in Substeps(dt) substeps, P⁻ = Φ·P·Φᵀ + Q·h per
  /// substep with Φ the 4th-order Taylor polynomial of h·J (RK4's order), J at the substep's start.
  void Predict(const DragBitString<double>& f, sim::Rk4<DragBitString<double>>& rk4, double dt, double motor_torque,
               double rop, Eigen::VectorXd& z, Eigen::MatrixXd& p) const;

  /// The measurement update in Joseph form with φr, ωr and, while the bit cuts at z, W.
  void Update(const DragBitLaw& bit, double rop, double phi_r, double omega_r, double wob,
              Eigen::VectorXd& z, Eigen::MatrixXd& p) const;

  const Eigen::MatrixXd& process_noise() const { return q_; }  ///< Q per s, (ns + 1)²
  const Eigen::Matrix3d& measurement_noise() const { return r_; }

 private:
  Eigen::MatrixXd q_;
  Eigen::Matrix3d r_;
  double fastest_;  ///< |λ| bound of the linear part, for the substeps
};

}  // namespace derrick::estimators
