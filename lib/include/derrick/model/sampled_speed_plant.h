#pragma once

// An identified discrete-time model of the hoist (a NARX, nonlinear state-space, Hammerstein–Wiener
// or Wiener–Hammerstein model of `derrick identify`) as the plant of derrick's vertical loop, the
// nonlinear counterpart of linear_speed_plant.h (issue 17, item 5). The model maps the drawworks
// motor torque u (N·m, in deviations from the operating point it was identified around, as the
// detrended logs were) to the hook speed v (m/s) at its own sample time Ts, the way the logs it was
// fitted to were taken: the torque sampled at each instant kTs and held, the speed measured at
// each instant and held until the next. Between the instants the plant does nothing but integrate
// the held speed into the hook position.
//
// The plant steps itself (sim::SteppedPlant): Ts must be a whole number M of simulation steps dt.
// At the start of each sample interval it takes u(k), the command at that instant; after M steps
// it advances the model, x(k+1) = f(x(k), u(k)), and holds the new speed v(k+1) = h(x(k+1)). The
// model's output must not depend on the input of the same instant (a delay of at least one
// sample): the loop's controller computes u(k) from v(k), so a model with direct feedthrough would
// be an algebraic loop (identification/model_stepper.h refuses such models).
//
// State [held hook speed (m/s), hook position (m), steps into the interval, the held torque (N·m)].
// The model's own history (its lagged outputs and inputs, or its state) lives in the SampledModel
// the plant owns: a SampledSpeedPlant is one simulation's, built for it and not shared.

#include <array>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/scalar.h"
#include "derrick/sim/plant_concept.h"

namespace derrick::model {

/// An identified model run one sample at a time on signals of scalar T (double, or a Jet where a
/// tuned loop around it is differentiated); its coefficients are fixed.
template <typename T>
class SampledModel {
 public:
  virtual ~SampledModel() = default;
  /// ŷ(k), from the inputs before k (the model's delay is at least one sample).
  virtual T Output() const = 0;
  /// Feeds u(k): the model moves to instant k + 1.
  virtual void Advance(const T& u) = 0;
};

template <typename T>
class SampledSpeedPlant final {
 public:
  using Scalar = T;
  using State = Eigen::Matrix<T, Eigen::Dynamic, 1>;
  using Input = HoistInput<T>;
  static constexpr int kSpeed = 0, kPosition = 1, kPhase = 2, kHeldTorque = 3;
  static constexpr int kHookSpeedIndex = kSpeed;
  static const T& HookPosition(const State& x) { return x[kPosition]; }

  /// `model` from rest (its history zero); `sample_time` its Ts, `dt` the simulation step. InputError
  /// naming `what` unless Ts is a whole number of steps (within 1e-9 of one).
  SampledSpeedPlant(std::unique_ptr<SampledModel<T>> model, double sample_time, double dt, const std::string& what)
      : model_(std::move(model)) {
    const double ratio = sample_time / dt;
    steps_per_sample_ = static_cast<int>(std::lround(ratio));
    if (!(dt > 0.0) || !(sample_time > 0.0) || steps_per_sample_ < 1 ||
        std::abs(ratio - steps_per_sample_) > 1e-9 * ratio) {
      throw InputError(what + ": the model's sample time " + std::to_string(sample_time) +
                       " s is not a whole number of simulation steps of " + std::to_string(dt) +
                       " s (set the step dt to Ts/M for a whole M)");
    }
  }

  int num_states() const { return 4; }
  int steps_per_sample() const { return steps_per_sample_; }
  static constexpr std::array<const char*, 4> kStateNames = {"hook_speed", "hook_position", "sample_phase", "held_motor_torque"};
  static constexpr std::array<const char*, 4> kStateUnits = {"m/s", "m", "1", "N.m"};
  std::string StateName(int i) const { return kStateNames[i]; }
  std::string StateUnit(int i) const { return kStateUnits[i]; }

  /// At rest at `hook_position` (m): the model's output from rest, at the first instant.
  State RestingState(const T& hook_position) const {
    State x = State::Zero(4);
    x[kSpeed] = model_->Output();
    x[kPosition] = hook_position;
    return x;
  }

  /// One simulation step: the torque is taken at the interval's start; the model advances at its end.
  /// Const because the simulator holds plants as const: the model it advances is this simulation's own.
  void Step(const Input& u, double dt, State& x) const {
    int phase = static_cast<int>(ValueOf(x[kPhase]));
    if (phase == 0) x[kHeldTorque] = u.motor_command;
    x[kPosition] += x[kSpeed] * T(dt);  // exact: the speed is held over the step
    if (++phase == steps_per_sample_) {
      model_->Advance(x[kHeldTorque]);
      x[kSpeed] = model_->Output();
      phase = 0;
    }
    x[kPhase] = T(static_cast<double>(phase));
  }

  static constexpr std::array<const char*, 3> kSignalNames = {"hook_position", "hook_speed", "motor_torque"};
  static constexpr std::array<const char*, 3> kSignalUnits = {"m", "m/s", "N.m"};
  void EvaluateSignals(const State& x, const Input& u, double* out) const {
    out[0] = ValueOf(x[kPosition]);
    out[1] = ValueOf(x[kSpeed]);
    out[2] = ValueOf(u.motor_command);
  }

 private:
  std::unique_ptr<SampledModel<T>> model_;
  int steps_per_sample_ = 1;
};

static_assert(sim::LoggedPlant<SampledSpeedPlant<double>>, "SampledSpeedPlant implements the plant contract");
static_assert(sim::SteppedPlant<SampledSpeedPlant<double>>, "SampledSpeedPlant steps itself");

}  // namespace derrick::model
