#pragma once

#include <concepts>
#include <cstddef>
#include <string>

namespace derrick::sim {

/// The scalar contract of a continuous plant (DESIGN.md §3): ẋ = f(x, u) in any scalar T (double
/// for simulation, a ceres::Jet where a simulation is differentiated), integrated by sim::Rk4 and run
/// by sim::Simulate. Each model of lib/model static_asserts it beside its definition.
///   using Scalar = T; using State = Eigen vector of T; using Input = the inputs held over a step;
///   int num_states() const;             // the state's size (fixed-size plants still report it)
///   std::string-like StateName(int i);  // names the state in divergence reports
///   void CalcDerivatives(const State& x, const Input& u, State& xdot) const;
template <class P>
concept ContinuousPlant = requires(const P& plant, const typename P::State& x, const typename P::Input& u,
                                   typename P::State& xdot, int i) {
  typename P::Scalar;
  { plant.num_states() } -> std::convertible_to<int>;
  { plant.StateName(i) } -> std::convertible_to<std::string>;
  plant.CalcDerivatives(x, u, xdot);
};

/// A plant that advances itself by one step of dt instead of being integrated: a sampled-data
/// model (an identified discrete-time model between its sample instants, model/sampled_speed_plant.h).
///   void Step(const Input& u, double dt, State& x) const;   // x(t) -> x(t + dt), u held over the step
template <class P>
concept SteppedPlant = requires(const P& plant, const typename P::Input& u, double dt, typename P::State& x, int i) {
  typename P::Scalar;
  { plant.num_states() } -> std::convertible_to<int>;
  { plant.StateName(i) } -> std::convertible_to<std::string>;
  plant.Step(u, dt, x);
};

/// What sim::Simulate runs: a plant it integrates, or one that steps itself.
template <class P>
concept SimulatedPlant = ContinuousPlant<P> || SteppedPlant<P>;

/// A plant whose outputs a closed loop logs and watches (the case loop of lib/loop): named signals
/// with units, evaluated in double whatever the scalar.
///   static constexpr std::array<const char*, N> kSignalNames, kSignalUnits;
///   void EvaluateSignals(const State& x, const Input& u, double* out) const;
template <class P>
concept LoggedPlant = SimulatedPlant<P> && requires(const P& plant, const typename P::State& x,
                                                     const typename P::Input& u, double* out) {
  { P::kSignalNames.size() } -> std::convertible_to<std::size_t>;
  { P::kSignalUnits.size() } -> std::convertible_to<std::size_t>;
  plant.EvaluateSignals(x, u, out);
};

}  // namespace derrick::sim
