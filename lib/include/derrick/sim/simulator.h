#pragma once

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/sim/rk4.h"
#include "derrick/sim/simulation_clock.h"

namespace derrick::sim {

/// Checks a state after a step: every entry finite (value and derivatives) and |value| ≤ bound.
/// Throws DivergenceError naming the time and the state (plant.StateName(i)).
template <class Plant>
void CheckState(const Plant& plant, const typename Plant::State& x, double t, double bound) {
  for (int i = 0; i < x.size(); ++i) {
    const bool finite = IsFinite(x[i]);
    if (finite && std::abs(ValueOf(x[i])) <= bound) continue;
    std::ostringstream os;
    os << "simulation diverged at t = " << t << " s: state '" << plant.StateName(i) << "' = " << ValueOf(x[i]);
    if (finite) os << " exceeds the bound " << bound;
    throw DivergenceError(os.str(), t, plant.StateName(i));
  }
}

/// The loop that a simulation runs: controllers and supervisors at their sample time, exogenous
/// signals and logging. Loop concept (all methods may be no-ops):
///   void Exogenous(int64_t k, double t, Input& u);            // every plant step, before it
///   void Sample(int64_t k, double t, const State& x, Input& u); // every clock.control_every steps
///   void Log(int64_t k, double t, const State& x, const Input& u); // every clock.log_every steps
/// Sample() writes the controller outputs into u; they are then held (zero-order hold) until the
/// next sample. The plant is stepped with RK4 at dt.
///
/// Runs clock.steps steps from x (updated in place). Throws DivergenceError on a non-finite state
/// or a state above `state_bound`; the logged rows up to then stay in the loop's log.
template <class Plant, class Loop>
void Simulate(const Plant& plant, const SimulationClock& clock, Loop& loop, typename Plant::State& x,
              typename Plant::Input& u, double state_bound = 1e15) {
  Rk4<Plant> rk4(plant.num_states());
  CheckState(plant, x, 0.0, state_bound);
  for (int64_t k = 0; k < clock.steps; ++k) {
    const double t = clock.TimeAt(k);
    loop.Exogenous(k, t, u);
    if (k % clock.control_every == 0) loop.Sample(k, t, x, u);
    if (k % clock.log_every == 0) loop.Log(k, t, x, u);
    rk4.Step(plant, u, clock.dt, x);
    CheckState(plant, x, clock.TimeAt(k + 1), state_bound);
  }
  const double t_end = clock.TimeAt(clock.steps);
  loop.Exogenous(clock.steps, t_end, u);
  if (clock.steps % clock.log_every == 0) loop.Log(clock.steps, t_end, x, u);
}

}  // namespace derrick::sim
