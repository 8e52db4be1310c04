#pragma once

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"
#include "job/simulate_spec.h"

namespace derrick::app {

/// `derrick simulate`: reads the job, runs every case, writes summary.json, the CSV time series,
/// the plots and report.md into the output folder, all or nothing. Returns the exit code (0, or 1
/// when the simulation diverged); throws InputError for bad input (exit 2). `summary` receives
/// the summary that was written, for callers such as the demo and the tests.
int RunSimulateJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);


/// The job-file keys of `derrick simulate`, for --help.
std::string SimulateHelp();

}  // namespace derrick::app
