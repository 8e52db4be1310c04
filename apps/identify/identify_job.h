#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"

namespace derrick::app {

/// `derrick identify JOB.toml`: fits output-error (transfer-function), Hammerstein–Wiener and
/// Wiener–Hammerstein models to the estimation experiments on simulation error, validates every
/// model on every experiment by free-run simulation (fit % and RMS as MATLAB's compare, residual
/// correlation tests as resid), and writes models.json (loadable by the loop-shaping controller:
/// plant = "file"), summary.json, measured-against-simulated plots and report.md. Returns the exit
/// code (0 ok, 1 a model failed to fit, 2 bad input, nothing written).
int RunIdentifyJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

std::string IdentifyHelp();

/// The stderr warning of an identify job whose fits gave models but ended before their optimality
/// test held (`fits`: "label (status)" each): not a failure, but never silent, --quiet or not
/// (docs/errors.md). Nothing when `fits` is empty.
void WarnUnconvergedFits(const std::vector<std::string>& fits);

}  // namespace derrick::app
