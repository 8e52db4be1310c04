#pragma once

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/sim/plant_concept.h"
#include "derrick/sim/rk4.h"
#include "derrick/sim/simulation_clock.h"

namespace derrick::sim {

/// How a simulation ended: it ran to the end, or it diverged at `time` in `state` (a state that is
/// not finite or above the bound, or a loop that declared the run out of bounds by throwing
/// DivergenceError from one of its hooks, e.g. tuning's envelope check).
struct SimulationOutcome {
  bool diverged = false;
  double time = 0.0;      ///< s, when it diverged
  std::string state;      ///< the state or signal that diverged
  std::string message;    ///< one line: what diverged, when, and its value

  explicit operator bool() const { return !diverged; }
  /// Throws the divergence as a DivergenceError (for jobs, whose exit code it sets).
  void ThrowIfDiverged() const {
    if (diverged) throw DivergenceError(message, time, state);
  }
};

/// The divergence of state x after a step, if any: an entry not finite (value or derivatives) or
/// with |value| above `bound`, named by plant.StateName(i).
template <class Plant>
bool DivergedState(const Plant& plant, const typename Plant::State& x, double t, double bound, SimulationOutcome& out) {
  for (int i = 0; i < x.size(); ++i) {
    const bool finite = IsFinite(x[i]);
    if (finite && std::abs(ValueOf(x[i])) <= bound) continue;
    std::ostringstream os;
    os << "simulation diverged at t = " << t << " s: state '" << plant.StateName(i) << "' = " << ValueOf(x[i]);
    if (finite) os << " exceeds the bound " << bound;
    out = SimulationOutcome{true, t, plant.StateName(i), os.str()};
    return true;
  }
  return false;
}

/// How the simulation advances a plant by dt: RK4 for a continuous plant, the plant's own step for
/// a stepped one.
template <class Plant>
class PlantStepper final {
 public:
  explicit PlantStepper(int num_states) : rk4_(num_states) {}
  void Step(const Plant& plant, const typename Plant::Input& u, double dt, typename Plant::State& x) {
    rk4_.Step(plant, u, dt, x);
  }

 private:
  Rk4<Plant> rk4_;
};
template <SteppedPlant Plant>
  requires(!ContinuousPlant<Plant>)
class PlantStepper<Plant> final {
 public:
  explicit PlantStepper(int) {}
  void Step(const Plant& plant, const typename Plant::Input& u, double dt, typename Plant::State& x) {
    plant.Step(u, dt, x);
  }
};

/// The loop that a simulation runs: controllers and supervisors at their sample time, exogenous
/// signals and logging. Loop concept (all methods may be no-ops):
///   void Exogenous(int64_t k, double t, Input& u);            // every plant step, before it
///   void Sample(int64_t k, double t, const State& x, Input& u); // every clock.control_every steps
///   void Log(int64_t k, double t, const State& x, const Input& u); // every clock.log_every steps
/// Sample() writes the controller outputs into u; they are then held (zero-order hold) until the
/// next sample. The plant is stepped with RK4 at dt (or steps itself: SteppedPlant).
///
/// Runs clock.steps steps from x (updated in place) and says how it ended: a divergence (a
/// non-finite state, a state above `state_bound`, or a DivergenceError from the loop) is an
/// outcome, not an exception, so a solver evaluating simulations rejects the point without an
/// exception crossing it. The logged rows up to the divergence stay in the loop's log.
template <SimulatedPlant Plant, class Loop>
SimulationOutcome TrySimulate(const Plant& plant, const SimulationClock& clock, Loop& loop, typename Plant::State& x,
                              typename Plant::Input& u, double state_bound = 1e15) {
  PlantStepper<Plant> stepper(plant.num_states());
  SimulationOutcome outcome;
  if (DivergedState(plant, x, 0.0, state_bound, outcome)) return outcome;
  try {
    for (int64_t k = 0; k < clock.steps; ++k) {
      const double t = clock.TimeAt(k);
      loop.Exogenous(k, t, u);
      if (k % clock.control_every == 0) loop.Sample(k, t, x, u);
      if (k % clock.log_every == 0) loop.Log(k, t, x, u);
      stepper.Step(plant, u, clock.dt, x);
      if (DivergedState(plant, x, clock.TimeAt(k + 1), state_bound, outcome)) return outcome;
    }
    const double t_end = clock.TimeAt(clock.steps);
    loop.Exogenous(clock.steps, t_end, u);
    if (clock.steps % clock.log_every == 0) loop.Log(clock.steps, t_end, x, u);
  } catch (const DivergenceError& e) {
    return SimulationOutcome{true, e.time(), e.signal(), e.what()};
  }
  return outcome;
}

/// TrySimulate for jobs: throws DivergenceError naming the time and the state when it diverges.
template <SimulatedPlant Plant, class Loop>
void Simulate(const Plant& plant, const SimulationClock& clock, Loop& loop, typename Plant::State& x,
              typename Plant::Input& u, double state_bound = 1e15) {
  TrySimulate(plant, clock, loop, x, u, state_bound).ThrowIfDiverged();
}

}  // namespace derrick::sim
