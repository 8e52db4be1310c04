#include "derrick/estimators/luenberger_observer.h"

#include <string>

#include "derrick/input_error.h"

namespace derrick::estimators {

LuenbergerObserver::LuenbergerObserver(const ObserverModel& model, Eigen::MatrixXd gain, Eigen::VectorXd initial)
    : model_(&model), l_(std::move(gain)), x_(std::move(initial)) {
  const int ns = model.num_states();
  if (l_.rows() != ns || l_.cols() != 2 || x_.size() != ns) {
    throw InputError("observer: gain " + std::to_string(l_.rows()) + "x" + std::to_string(l_.cols()) + " and state of " +
                     std::to_string(x_.size()) + " for order " + std::to_string(ns) + ", expected " +
                     std::to_string(ns) + "x2 and " + std::to_string(ns));
  }
  if (!l_.allFinite() || !x_.allFinite()) throw InputError("observer: the gain or the initial state is not finite");
  k1_.resize(ns);
  k2_.resize(ns);
  k3_.resize(ns);
  k4_.resize(ns);
  tmp_.resize(ns);
}

void LuenbergerObserver::Derivative(const Eigen::VectorXd& x, double tm, double phi, double omega,
                                    Eigen::VectorXd& dx) const {
  dx.noalias() = model_->a * x;
  dx += model_->b * tm;
  // y − C·x̂ with C selecting x1 and x2.
  dx += l_.col(0) * (phi - x(0));
  dx += l_.col(1) * (omega - x(1));
}

void LuenbergerObserver::Step(double dt, double tm, double phi, double omega) {
  Derivative(x_, tm, phi, omega, k1_);
  tmp_ = x_ + 0.5 * dt * k1_;
  Derivative(tmp_, tm, phi, omega, k2_);
  tmp_ = x_ + 0.5 * dt * k2_;
  Derivative(tmp_, tm, phi, omega, k3_);
  tmp_ = x_ + dt * k3_;
  Derivative(tmp_, tm, phi, omega, k4_);
  x_ += (dt / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
}

}  // namespace derrick::estimators
