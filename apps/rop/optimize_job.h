#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"

namespace derrick::app {

/// `derrick optimize JOB.toml`: WOB/RPM optimisation of 3.7 with Ipopt (solvers/drilling_optimizer.h),
/// cross-checked by NLopt's SLSQP. Either one problem over the job's [[interval]]s (a bit run: one
/// interval for the classic cost-per-foot optimum, several for a schedule), or, with
/// [intervals] from_fit = "…/rop_models.json" of `derrick fit-rop`, one single-interval problem per
/// fitted depth window, reported with the ROP gain over the window's logged WOB and RPM. Writes
/// summary.json, schedule.csv, report.md and the schedule plot, all or nothing; exit 1 when a problem
/// is infeasible or the solver fails (its status is in the outputs).
int RunOptimizeJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

std::string OptimizeHelp();

}  // namespace derrick::app
