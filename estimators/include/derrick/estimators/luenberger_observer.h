#pragma once

// The bit-speed observer (7.4)/(7.9) of the torsional string, measured at the surface:
//
//   const ObserverModel m = MakeObserverModel(params, 3);                      // order 8
//   LuenbergerObserver observer(m, PlaceObserverPoles(m, ShiftedPoles(m, 2.0)).gain,
//                               Eigen::VectorXd::Zero(m.num_states()));
//   for (each sample k) {
//     observer.Step(dt, tm[k], phi_r[k], omega_r[k]);                          // Tm and y held over dt
//     use(observer.bit_speed());
//   }
//
// x̂' = A·x̂ + B·Tm + L·(y − C·x̂), y = [φr, ωr], integrated by sim::Rk4 (the library's RK4, as every
// plant of lib/model is) over steps of dt with Tm and y held. Each step costs O(nnz(A) + ns): four
// sparse products with the banded string matrix and four rank-2 corrections, never the dense
// A − L·C, so an observer of order 200 costs about 100 times one of order 2. Allocation-free after
// construction.
//
// Step size: RK4 is stable for dt·|λ| below ≈ 2.7 for the eigenvalues λ of A − L·C
// (AnalyseObserver's max_magnitude): a gain with fast poles needs a short step, or several Step
// calls per sample.
//
// The observer knows neither the bit torque nor the Coulomb friction at the top (the thesis's (7.9)
// has no E term): they are the model error the gain has to reject, which is why the bit-speed
// estimate lags in the stick-slip cycle.
//
// Ownership: the observer keeps its own copy of the model's A and B (and of the gain), so the
// ObserverModel it was built from may be destroyed or changed after construction.
//
// Scalar: BasicLuenbergerObserver<T> runs in any scalar T that Eigen and derrick/scalar.h accept,
// e.g. ceres::Jet to differentiate the estimate with respect to the gain, the initial state or the
// measurements (tuning a gain against a logged run). The model's matrices enter as constants: the
// linear string model (MakeObserverModel, lib/model's MakeTorsionalLinearModel) is built in double.
// LuenbergerObserver is the double instantiation, compiled once in the library (extern template).

#include <string>
#include <utility>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "derrick/estimators/observer_model.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/sim/rk4.h"

namespace derrick::estimators {

template <typename T>
class BasicLuenbergerObserver final {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = VectorX<T>;

  /// gain: ns × 2; initial: the starting estimate (ns values). Throws InputError for other sizes
  /// or a value that is not finite.
  BasicLuenbergerObserver(const ObserverModel& model, Matrix gain, Vector initial);

  /// One step of dt (s) with the motor torque Tm and the measurements φr, ωr held over it.
  void Step(double dt, const T& motor_torque, const T& phi_r, const T& omega_r);

  const Vector& state() const { return x_; }
  T bit_speed() const { return x_(x_.size() - 1); }
  int order() const { return static_cast<int>(x_.size()); }

 private:
  // The observer as a plant of sim::Rk4 (its Plant concept): state x̂, input [Tm, φr, ωr].
  struct Dynamics {
    using State = Vector;
    struct Input {
      T motor_torque, phi_r, omega_r;
    };
    Eigen::SparseMatrix<T> a;
    Vector b;
    Matrix l;

    int num_states() const { return static_cast<int>(b.size()); }
    void CalcDerivatives(const State& x, const Input& u, State& dx) const {
      dx.noalias() = a * x;
      dx += b * u.motor_torque;
      // y − C·x̂ with C selecting x1 and x2.
      dx += l.col(0) * (u.phi_r - x(0));
      dx += l.col(1) * (u.omega_r - x(1));
    }
  };

  Dynamics dynamics_;
  sim::Rk4<Dynamics> rk4_;
  Vector x_;
};

using LuenbergerObserver = BasicLuenbergerObserver<double>;

template <typename T>
BasicLuenbergerObserver<T>::BasicLuenbergerObserver(const ObserverModel& model, Matrix gain, Vector initial)
    : dynamics_{model.a.cast<T>(), model.b.cast<T>(), std::move(gain)},
      rk4_(model.num_states()),
      x_(std::move(initial)) {
  const int ns = model.num_states();
  const Matrix& l = dynamics_.l;
  if (l.rows() != ns || l.cols() != 2 || x_.size() != ns) {
    throw InputError("observer: gain " + std::to_string(l.rows()) + "x" + std::to_string(l.cols()) + " and state of " +
                     std::to_string(x_.size()) + " for order " + std::to_string(ns) + ", expected " +
                     std::to_string(ns) + "x2 and " + std::to_string(ns));
  }
  bool finite = true;
  for (Eigen::Index i = 0; i < l.size(); ++i) finite = finite && derrick::IsFinite(l(i));
  for (Eigen::Index i = 0; i < x_.size(); ++i) finite = finite && derrick::IsFinite(x_(i));
  if (!finite) throw InputError("observer: the gain or the initial state is not finite");
}

template <typename T>
void BasicLuenbergerObserver<T>::Step(double dt, const T& motor_torque, const T& phi_r, const T& omega_r) {
  rk4_.Step(dynamics_, typename Dynamics::Input{motor_torque, phi_r, omega_r}, dt, x_);
}

extern template class BasicLuenbergerObserver<double>;

}  // namespace derrick::estimators
