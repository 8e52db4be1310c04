#pragma once

#include <Eigen/Core>

// [[gnu::flatten]] inlines every call below Rk4::Step into it. That is what makes the fixed-size
// plants fast (benchmarks/model_benchmark), but under AddressSanitizer the instrumented, flattened
// Jet instantiations of the tuning loop take GCC tens of minutes to compile, so sanitizer builds
// (which measure correctness, not speed) leave the inlining to the compiler.
#if defined(__SANITIZE_ADDRESS__)
#define DERRICK_FLATTEN
#else
#define DERRICK_FLATTEN [[gnu::flatten]]
#endif

namespace derrick::sim {

/// A zero state of the plant's state type: fixed-size states ignore `n`.
template <class State>
State ZeroState(int n) {
  if constexpr (State::RowsAtCompileTime == Eigen::Dynamic) {
    return State::Zero(n);
  } else {
    return State::Zero();
  }
}

/// Classic fixed-step fourth-order Runge–Kutta on a plant (DESIGN.md §4).
///
/// Plant concept: `using State`, `using Input`, `int num_states() const` and
/// `void CalcDerivatives(const State& x, const Input& u, State& xdot) const`. The input is held over
/// the step (zero-order hold of the controller output and of the exogenous signals at dt).
/// The four stage buffers are allocated once here, so Step() never allocates, also for dynamic-size
/// states. An Rk4 object is not shared between threads; make one per simulation.
template <class Plant>
class Rk4 final {
 public:
  using State = typename Plant::State;
  using Input = typename Plant::Input;
  using Scalar = typename State::Scalar;

  explicit Rk4(int num_states)
      : k1_(ZeroState<State>(num_states)), k2_(k1_), k3_(k1_), k4_(k1_), stage_(k1_) {}

  // flatten: the four derivative evaluations are inlined into one function, so the compiler can
  // schedule across them. Fixed-size states use stage buffers on the stack, which the compiler
  // knows alias nothing else; dynamic-size states use the buffers allocated once above.
  DERRICK_FLATTEN void Step(const Plant& plant, const Input& u, double dt, State& x) {
    if constexpr (State::RowsAtCompileTime == Eigen::Dynamic) {
      StepWith(plant, u, dt, x, k1_, k2_, k3_, k4_, stage_);
    } else {
      State k1, k2, k3, k4, stage;
      StepWith(plant, u, dt, x, k1, k2, k3, k4, stage);
    }
  }

 private:
  static void StepWith(const Plant& plant, const Input& u, double dt, State& x, State& k1, State& k2, State& k3,
                       State& k4, State& stage) {
    const Scalar h(dt), half(0.5 * dt), sixth(dt / 6.0);
    plant.CalcDerivatives(x, u, k1);
    stage = x + half * k1;
    plant.CalcDerivatives(stage, u, k2);
    stage = x + half * k2;
    plant.CalcDerivatives(stage, u, k3);
    stage = x + h * k3;
    plant.CalcDerivatives(stage, u, k4);
    x += sixth * (k1 + Scalar(2.0) * (k2 + k3) + k4);
  }

  State k1_, k2_, k3_, k4_, stage_;
};

}  // namespace derrick::sim
