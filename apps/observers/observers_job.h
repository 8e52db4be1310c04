#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"

namespace derrick::app {

/// `derrick observers JOB.toml`, the observer-order benchmark of 9.3: for every section count of the
/// job's torsional plant it runs the simulate scenario once, then every observer method on the
/// simulation's surface signals (Tm, φr, ωr, W, v, sampled at log_interval), and compares the
/// estimates with the simulated bit speed, rock stiffness and torque on bit by the ISE of (7.11),
/// (7.16) and (7.17). Writes summary.json, report.md, the ISE / cost / eigenvalue plots and CSVs,
/// all or nothing. Returns 0, or 1 when the simulation itself diverged; observers that diverge are
/// a result (reported with the time), not an error.
int RunObserversJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

std::string ObserversHelp();

}  // namespace derrick::app
