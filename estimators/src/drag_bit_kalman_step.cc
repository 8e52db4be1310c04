#include "derrick/estimators/drag_bit_kalman_step.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "derrick/estimators/observer_gains.h"
#include "derrick/input_error.h"

namespace derrick::estimators {

DragBitKalmanStep::DragBitKalmanStep(const ObserverModel& model, const JointEstimatorNoise& noise) {
  if (!(noise.stiffness_variance > 0.0) || !(noise.angle_measurement > 0.0) || !(noise.speed_measurement > 0.0) ||
      !(noise.wob_measurement > 0.0)) {
    throw InputError("joint estimator: the noise variances must be positive");
  }
  const int ns = model.num_states();
  q_ = Eigen::MatrixXd::Zero(ns + 1, ns + 1);
  q_.topLeftCorner(ns, ns) = TorqueProcessNoise(model, noise.torque_variance, noise.angle_variance);
  q_(ns, ns) = noise.stiffness_variance;
  r_ = Eigen::Vector3d(noise.angle_measurement, noise.speed_measurement, noise.wob_measurement).asDiagonal();
  fastest_ = Eigen::EigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(model.a), false).eigenvalues().cwiseAbs().maxCoeff();
}

int DragBitKalmanStep::Substeps(double dt) const { return std::max(1, static_cast<int>(std::ceil(dt * fastest_ / 2.0))); }

void DragBitKalmanStep::Predict(const DragBitString<double>& f, sim::Rk4<DragBitString<double>>& rk4, double dt,
                                double tm, double rop, Eigen::VectorXd& z, Eigen::MatrixXd& p) const {
  const int substeps = Substeps(dt);
  const double h = dt / substeps;
  const int n = static_cast<int>(z.size());
  for (int s = 0; s < substeps; ++s) {
    // Φ from the Jacobian at the start of the substep, before rk4 moves z.
    const Eigen::MatrixXd hj = h * DragBitJacobian(f, z, rop);
    Eigen::MatrixXd phi_t = Eigen::MatrixXd::Identity(n, n), term = Eigen::MatrixXd::Identity(n, n);
    for (int k = 1; k <= 4; ++k) {
      term = term * hj / static_cast<double>(k);
      phi_t += term;
    }
    rk4.Step(f, DragBitString<double>::Input{tm, rop}, h, z);
    p = phi_t * p * phi_t.transpose() + q_ * h;
  }
}

void DragBitKalmanStep::Update(const DragBitLaw& bit, double rop, double phi, double omega, double wob,
                               Eigen::VectorXd& z, Eigen::MatrixXd& p) const {
  const int n = static_cast<int>(z.size()), ns = n - 1;
  const double wb = z(ns - 1);
  const bool cutting = DragBitCuts(bit, rop, wb);
  const int m = cutting ? 3 : 2;
  Eigen::MatrixXd hm = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd innovation(m);
  hm(0, 0) = 1.0;
  hm(1, 1) = 1.0;
  innovation(0) = phi - z(0);
  innovation(1) = omega - z(1);
  if (cutting && bit.form == DragBitLaw::Form::kCutting) {
    const double c = 2.0 * std::numbers::pi * bit.bit.bit_radius * bit.bit.xi * rop;
    hm(2, ns - 1) = -c * z(ns) / (wb * wb);
    hm(2, ns) = c / wb;
    innovation(2) = wob - c * z(ns) / wb;
  } else if (cutting) {
    const BitTermPartials d = DragBitWeightPartials(bit, rop, wb, z(ns));
    hm(2, ns - 1) = d.bit_speed;
    hm(2, ns) = d.stiffness;
    innovation(2) = wob - DragBitWeight(bit, rop, wb, z(ns));
  }
  const Eigen::MatrixXd s = hm * p * hm.transpose() + r_.topLeftCorner(m, m);
  const Eigen::MatrixXd k = p * hm.transpose() * s.inverse();
  z += k * innovation;
  const Eigen::MatrixXd ikh = Eigen::MatrixXd::Identity(n, n) - k * hm;
  p = ikh * p * ikh.transpose() + k * r_.topLeftCorner(m, m) * k.transpose();
}

}  // namespace derrick::estimators
