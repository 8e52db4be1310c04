#include "derrick/loop/run_case.h"

#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/model/sampled_speed_plant.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace derrick::loop {
namespace {

// Every lump spinning at the initial speed, the string untwisted.
template <class State>
void SpinString(State& x, int offset, double speed) {
  for (int i = offset + 1; i < x.size(); i += 2) x[i] = speed;
}

// Builds the setup's plant for `sections` lumps and its initial state, and calls
// f(plant, x0, top-drive torque limit, drawworks torque limit): RunOneCase and the step check
// build the same plant.
template <class F>
void WithCasePlant(const SimulationSetup& s, int sections, F&& f) {
  const model::RigParams& p = s.rig.params;
  if (s.plant == "torsional") {
    const auto plant = model::MakeTorsionalPlant<double>(p, model::StringOptionsFor(s.rig, sections), s.bit, s.ideal_actuators);
    auto x = sim::ZeroState<model::TorsionalPlant<double>::State>(plant.num_states());
    SpinString(x, 2, s.initial_rotary_speed);
    f(plant, x, p.top_drive_torque_max, 0.0);
  } else if (s.plant == "identified" && s.identified_sampled) {
    const model::SampledSpeedPlant<double> plant(s.identified_sampled(), s.identified_sample_time, s.clock.dt,
                                                 s.identified_name);
    f(plant, plant.RestingState(s.initial_hook_position), 0.0, p.drawworks_torque_max);
  } else if (s.plant == "identified") {
    const model::LinearSpeedPlant<double> plant(s.identified_numerator, s.identified_denominator, s.identified_name);
    f(plant, plant.RestingState(s.initial_hook_position), 0.0, p.drawworks_torque_max);
  } else if (s.plant == "hoist") {
    const auto plant = model::MakeHoistPlant<double>(p, s.rig.pipes, s.ideal_actuators);
    f(plant, plant.RestingState(s.initial_hook_position, 0.0), 0.0, p.drawworks_torque_max);
  } else {
    const auto plant = model::MakeDrillingPlant<double>(p, model::StringOptionsFor(s.rig, sections), s.bit, s.ideal_actuators);
    auto x = sim::ZeroState<model::DrillingPlant<double>::State>(plant.num_states());
    x.head<4>() = plant.hoist().RestingState(s.initial_hook_position, 0.0);
    SpinString(x, 6, s.initial_rotary_speed);
    f(plant, x, p.top_drive_torque_max, p.drawworks_torque_max);
  }
}

}  // namespace

CaseResult RunOneCase(const SimulationSetup& s, const CaseConfig& c) {
  CaseResult r;
  r.sections = c.sections;
  r.label = c.label;
  r.file_suffix = c.file_suffix;
  WithCasePlant(s, c.sections, [&](const auto& plant, auto x, double top_max, double draw_max) {
    RunCase(plant, x, s, c, top_max, draw_max, r);
  });
  return r;
}

std::optional<sim::Rk4ModeLimit> CasePlantStepLimit(const SimulationSetup& s, int sections) {
  if (s.plant != "torsional" && s.plant != "hoist" && s.plant != "drilling") return std::nullopt;
  std::optional<sim::Rk4ModeLimit> limit;
  WithCasePlant(s, sections, [&](const auto& plant, auto x, double, double) {
    using Plant = std::decay_t<decltype(plant)>;
    // The rig plants integrate continuous derivatives; the sampled identified plant has none.
    if constexpr (requires(typename Plant::State& dx) { plant.CalcDerivatives(x, typename Plant::Input{}, dx); }) {
      if (x.size() > kMostStatesChecked) return;
      // In motion: the friction laws switch at zero speed (the stick band, the hoisting
      // efficiency's direction), where a difference quotient across the switch is no mode of the
      // plant. Every lump turning at a few stick bands and the hook hoisting at 0.1 m/s (off the
      // rock: no rock stiffness, no hook speed into the bit), all laws are smooth. The bit's
      // cutting law (3.22)-(3.32) is left out: its stiffness depends on the depth of cut, so on
      // the operating point, which a job's run sets and this point does not know.
      const double spin = std::max({1.0, 10.0 * s.rig.params.stick_band, std::abs(s.initial_rotary_speed)});
      if (s.plant == "torsional") SpinString(x, 2, spin);
      if (s.plant == "drilling") SpinString(x, 6, spin);
      if (s.plant != "torsional") x[3] = -0.1;
      const typename Plant::Input u{};  // no commands, no rock (ε = 0)
      limit = sim::Rk4LimitOfJacobian(sim::NumericJacobian(plant, x, u), s.clock.dt);
    }
  });
  return limit;
}

}  // namespace derrick::loop
