#pragma once

// What `derrick simulate` says of an emergency stop ([faults], [emergency_stops]): per case the
// stop's numbers in summary.json and the report (loop/stop_analysis.h), a warning when the hook did
// not come to rest, left the travel limits or its lines would slacken, and the figures of the stop:
// the hook speed with its reference and the travel since the trigger; the drum torques (the
// motors', the brake's capacity) with the load cell's reading; with a string, the top drive's
// speed and torque. Each marks the trigger and the rest.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/loop/case_loop.h"
#include "derrick/loop/stop_analysis.h"
#include "job/simulate_spec.h"
#include "simulate/simulate_figures.h"

namespace derrick::app {

/// The stop of one case (nothing when the chart stayed normal).
std::optional<loop::StopAnalysis> AnalyseCaseStop(const SimulateSpec& spec, const loop::CaseResult& r);
nlohmann::json StopJson(const loop::StopAnalysis& s);
/// Problems a reader must not miss: no rest by the end of the run, a travel limit passed.
std::vector<std::string> StopWarnings(const loop::StopAnalysis& s, const std::string& label);
/// The report's row: case, trigger, cause, category, speed, time to rest, distance, to the limit,
/// peak deceleration, within limits.
std::vector<std::string> StopRow(const loop::StopAnalysis& s, const std::string& label);
const std::vector<std::string>& StopRowHeaders();
std::vector<SimulateFigure> StopFigures(const SimulateSpec& spec, const loop::CaseResult& r,
                                        const loop::StopAnalysis& s);

}  // namespace derrick::app
