#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "job/job_table.h"
#include "job/run_options.h"

namespace derrick::app {

/// `derrick identify JOB.toml` with a [greybox] table: fits a physical model (the torsional rig:
/// a string driven by its measured top speed, with each bit law of `laws`) to the estimation
/// experiments on simulation error, validates every law free-run on every experiment, and writes
/// the parameters with their uncertainty, the law comparison (validation fit, AIC, limit-cycle
/// statistics), models.json, the free-run and hysteresis plots and report.md. Returns the exit code.
int RunGreyBoxJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

/// Reads and checks a grey-box job as RunGreyBoxJob does before its output folder (the fuzz
/// target's entry). Throws InputError.
void CheckGreyBoxJob(const JobFile& job);

std::string GreyBoxHelp();

}  // namespace derrick::app
