#include "derrick/loop/run_case.h"

#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/model/sampled_speed_plant.h"

namespace derrick::loop {
namespace {

// Every lump spinning at the initial speed, the string untwisted.
template <class State>
void SpinString(State& x, int offset, double speed) {
  for (int i = offset + 1; i < x.size(); i += 2) x[i] = speed;
}

}  // namespace

CaseResult RunOneCase(const SimulationSetup& s, const CaseConfig& c) {
  CaseResult r;
  const int sections = c.sections;
  r.sections = sections;
  r.label = c.label;
  r.file_suffix = c.file_suffix;
  const model::RigParams& p = s.rig.params;
  if (s.plant == "torsional") {
    const auto plant = model::MakeTorsionalPlant<double>(p, model::StringOptionsFor(s.rig, sections), s.bit, s.ideal_actuators);
    auto x = sim::ZeroState<model::TorsionalPlant<double>::State>(plant.num_states());
    SpinString(x, 2, s.initial_rotary_speed);
    RunCase(plant, x, s, c, p.top_drive_torque_max, 0.0, r);
  } else if (s.plant == "identified" && s.identified_sampled) {
    const model::SampledSpeedPlant<double> plant(s.identified_sampled(), s.identified_sample_time, s.clock.dt,
                                                 s.identified_name);
    RunCase(plant, plant.RestingState(s.initial_hook_position), s, c, 0.0, p.drawworks_torque_max, r);
  } else if (s.plant == "identified") {
    const model::LinearSpeedPlant<double> plant(s.identified_numerator, s.identified_denominator, s.identified_name);
    RunCase(plant, plant.RestingState(s.initial_hook_position), s, c, 0.0, p.drawworks_torque_max, r);
  } else if (s.plant == "hoist") {
    const auto plant = model::MakeHoistPlant<double>(p, s.rig.pipes, s.ideal_actuators);
    RunCase(plant, plant.RestingState(s.initial_hook_position, 0.0), s, c, 0.0, p.drawworks_torque_max, r);
  } else {
    const auto plant = model::MakeDrillingPlant<double>(p, model::StringOptionsFor(s.rig, sections), s.bit, s.ideal_actuators);
    auto x = sim::ZeroState<model::DrillingPlant<double>::State>(plant.num_states());
    x.head<4>() = plant.hoist().RestingState(s.initial_hook_position, 0.0);
    SpinString(x, 6, s.initial_rotary_speed);
    RunCase(plant, x, s, c, p.top_drive_torque_max, p.drawworks_torque_max, r);
  }
  return r;
}

}  // namespace derrick::loop
