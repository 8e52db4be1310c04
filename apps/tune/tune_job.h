#pragma once

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"
#include "tune/tune_spec.h"

namespace derrick::app {

/// `derrick tune JOB.toml`: tunes a controller against closed-loop scenarios (Ceres LM on the ISE,
/// robust or gain-scheduled), or to step-response requirements (NLopt / Ipopt), and writes
/// tuned.toml, summary.json, responses.csv per scenario, plots and report.md. Returns the exit
/// code: 0 converged (requirements met), 1 not converged / not met (outputs still written),
/// 2 bad input (nothing written). `summary` receives summary.json's content.
int RunTuneJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

/// What the job needs at most (steps at every iteration's worst case, the Jacobian, the responses),
/// checked against the limits before anything runs.
ResourceEstimate EstimateTuneResources(const TuneSpec& spec, int threads, const std::string& where);

}  // namespace derrick::app
