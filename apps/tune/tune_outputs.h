#pragma once

// The outputs every tune method writes: responses before and after per scenario (CSV, plots,
// metrics), the tuned gains as TOML, and the metrics as JSON.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/solvers/bounded_parameter.h"
#include "support/output_directory.h"
#include "support/report.h"
#include "tune/tune_spec.h"

namespace derrick::app {

/// One scenario simulated with the initial and with the tuned gains.
struct BeforeAfter {
  const TuningScenario* scenario = nullptr;
  TuningResponse before, after;
};

/// The scenario's response with the initial gains: the start check and "before" run of a
/// requirement tune, and the cause of a start the least-squares solver refused. Throws InputError naming the scenario
/// and the cause when the initial gains cannot build the controller or make the loop diverge: a
/// bad job (exit 2), caught before any optimiser runs. `where` is the scenario's place in the job
/// (TuneSpec::scenario_where).
TuningResponse SimulateInitialGains(const TuneSpec& spec, const TuningScenario& scenario, const std::string& where);

/// Pairs each scenario's response at the start (`before[i]`, from SimulateInitialGains) with its
/// simulation at the tuned gains (gain_set_of[i] picks the set of scenario i).
std::vector<BeforeAfter> SimulateAfter(const TuneSpec& spec, const std::vector<TuningScenario>& scenarios,
                                       const std::vector<int>& gain_set_of, std::vector<TuningResponse> before,
                                       const std::vector<std::vector<double>>& tuned);

/// Starts the figures response_<scenario> and error_<scenario> (OutputDirectory::Plot, in the
/// formats of --plots) for the first `max_plots` scenarios and the worst one after tuning, then
/// writes responses_<scenario>.csv of every scenario while they render; sets summary["plots"] to
/// the directory's plot files, adds the per-scenario metrics to the summary and the before/after
/// table and the figures to the report.
void WriteBeforeAfter(const TuneSpec& spec, const std::vector<BeforeAfter>& runs, OutputDirectory& dir,
                      nlohmann::json& summary, ReportBuilder& report, int max_plots = 6);

/// tuned.toml: the controller section of a simulate job with the tuned gains, one per gain set.
std::string TunedToml(const TuneSpec& spec, const std::vector<std::string>& gain_set_names,
                      const std::vector<std::vector<double>>& values);

/// The parameters as JSON rows: name, initial, final, lower, upper, scale, at_bound.
nlohmann::json ParametersJson(const std::vector<solvers::BoundedParameter>& parameters, const std::vector<double>& values);

/// (5.83)-(5.87) as summary.json keys with their units ("ise_(m/s)^2.s", ...).
nlohmann::json MetricsJson(const metrics::Performance& p, const std::string& unit);

/// The unit of the loop's speed error: "m/s" or "rad/s".
std::string SpeedUnit(LoopKind kind);

}  // namespace derrick::app
