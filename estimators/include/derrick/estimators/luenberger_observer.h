#pragma once

#include <Eigen/Dense>

#include "derrick/estimators/observer_model.h"

namespace derrick::estimators {

/// The bit-speed observer (7.4)/(7.9), x̂' = A·x̂ + B·Tm + L·(y − C·x̂), y = [φr, ωr], integrated
/// with RK4 over steps of dt with Tm and y held. Each step costs O(nnz(A) + ns): four sparse
/// products with the banded string matrix and four rank-2 corrections, never the dense A − L·C,
/// so an observer of order 200 costs about 100 times one of order 2. Allocation-free after
/// construction. RK4 is stable for dt·|λ| below ≈ 2.7 for the eigenvalues λ of A − L·C
/// (AnalyseObserver's max_magnitude): a gain with fast poles needs a short step.
///
/// The observer knows neither the bit torque nor the Coulomb friction at the top (the thesis's (7.9)
/// has no E term): they are the model error the gain has to reject, which is why the bit-speed
/// estimate lags in the stick-slip cycle.
class LuenbergerObserver final {
 public:
  /// gain: ns × 2; initial: the starting estimate (ns values).
  LuenbergerObserver(const ObserverModel& model, Eigen::MatrixXd gain, Eigen::VectorXd initial);

  void Step(double dt, double motor_torque, double phi_r, double omega_r);

  const Eigen::VectorXd& state() const { return x_; }
  double bit_speed() const { return x_(x_.size() - 1); }
  int order() const { return static_cast<int>(x_.size()); }

 private:
  void Derivative(const Eigen::VectorXd& x, double tm, double phi, double omega, Eigen::VectorXd& dx) const;

  const ObserverModel* model_;
  Eigen::MatrixXd l_;
  Eigen::VectorXd x_, k1_, k2_, k3_, k4_, tmp_;
};

}  // namespace derrick::estimators
