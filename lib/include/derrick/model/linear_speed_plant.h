#pragma once

// An identified linear model of the hoist as the plant of derrick's vertical loop: the thesis's
// chapter-10 workflow, where the controllers are designed and tuned on the transfer function
// identified from the prototype's logs (STF1 of Table 10.1) before they meet the rig. The model
//
//   G(s) = V(s)/U(s) = (b1 s^(n-1) + … + bn) / (s^n + a1 s^(n-1) + … + an)
//
// maps the drawworks motor torque command u (N·m, as a deviation from the operating point the
// model was identified around: the logs were detrended, so no gravity compensation is added) to
// the hook speed v (m/s, positive down). It is realised in observable canonical form, so that the
// speed is the first state:
//
//   ẋ1 = −a1·x1 + x2 + b1·u,  ẋ2 = −a2·x1 + x3 + b2·u,  …,  ẋn = −an·x1 + bn·u,   v = x1,
//
// and the hook position p (m) integrates it: ṗ = x1. State [x1 … xn, p]. The motor torque is the
// command (the identified model includes the actuator). The weight on bit and the disturbance of
// HoistInput are not inputs of an identified model and are ignored.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/sim/plant_concept.h"

namespace derrick::model {

template <typename T>
class LinearSpeedPlant final {
 public:
  using Scalar = T;
  using State = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using Input = HoistInput<T>;

  /// `numerator` and `denominator` highest power first; the denominator's leading coefficient must
  /// be nonzero (it is normalised to 1) and the numerator of lower degree (a strictly proper model:
  /// an identified drawworks does not pass the torque through to the speed instantly). InputError
  /// naming `what` otherwise, or for a non-finite coefficient.
  LinearSpeedPlant(std::vector<double> numerator, std::vector<double> denominator, const std::string& what) {
    for (double c : numerator) {
      if (!std::isfinite(c)) throw InputError(what + ": a numerator coefficient is not finite");
    }
    for (double c : denominator) {
      if (!std::isfinite(c)) throw InputError(what + ": a denominator coefficient is not finite");
    }
    while (!numerator.empty() && numerator.front() == 0.0) numerator.erase(numerator.begin());
    if (denominator.size() < 2 || denominator.front() == 0.0) {
      throw InputError(what + ": the denominator must have degree >= 1 with a nonzero leading coefficient");
    }
    if (numerator.size() >= denominator.size()) {
      throw InputError(what + ": the model is not strictly proper (numerator degree " +
                       std::to_string(static_cast<int>(numerator.size()) - 1) + " >= denominator degree " +
                       std::to_string(static_cast<int>(denominator.size()) - 1) + ")");
    }
    const double lead = denominator.front();
    n_ = static_cast<int>(denominator.size()) - 1;
    a_.assign(n_, 0.0);
    b_.assign(n_, 0.0);
    for (int i = 0; i < n_; ++i) a_[i] = denominator[i + 1] / lead;
    // b1 … bn: the numerator right-aligned to degree n − 1.
    const int offset = n_ - static_cast<int>(numerator.size());
    for (size_t i = 0; i < numerator.size(); ++i) b_[offset + i] = numerator[i] / lead;
  }

  static constexpr int kHookSpeedIndex = 0;  ///< x1 is the speed (observable canonical form)
  /// The hook position, the last state.
  static const T& HookPosition(const State& x) { return x[x.size() - 1]; }

  int order() const { return n_; }
  int num_states() const { return n_ + 1; }
  std::string StateName(int i) const { return i < n_ ? "model_state" + std::to_string(i + 1) : "hook_position"; }
  std::string StateUnit(int i) const { return i == 0 ? "m/s" : i == n_ ? "m" : "1"; }

  void CalcDerivatives(const State& x, const Input& u, State& xdot) const {
    for (int i = 0; i < n_; ++i) {
      xdot[i] = T(-a_[i]) * x[0] + T(b_[i]) * u.motor_command;
      if (i + 1 < n_) xdot[i] += x[i + 1];
    }
    xdot[n_] = x[0];
  }

  /// At rest at `hook_position` (m): every model state zero.
  State RestingState(const T& hook_position) const {
    State x = State::Zero(n_ + 1);
    x[n_] = hook_position;
    return x;
  }

  static constexpr std::array<const char*, 3> kSignalNames = {"hook_position", "hook_speed", "motor_torque"};
  static constexpr std::array<const char*, 3> kSignalUnits = {"m", "m/s", "N.m"};
  void EvaluateSignals(const State& x, const Input& u, double* out) const {
    out[0] = ValueOf(x[n_]);
    out[1] = ValueOf(x[0]);
    out[2] = ValueOf(u.motor_command);
  }

 private:
  int n_ = 0;
  std::vector<double> a_, b_;
};

static_assert(sim::LoggedPlant<LinearSpeedPlant<double>>, "LinearSpeedPlant implements the plant contract");

}  // namespace derrick::model
