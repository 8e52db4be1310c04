#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "cli/run_options.h"
#include "job/job_table.h"

namespace derrick::app {

/// `derrick fit-rop JOB.toml`: fits rate-of-penetration models (Bourgoyne–Young, Bingham, Warren;
/// identification/rop_fit.h) to a drilling log over depth windows, each validated on its held-out
/// deepest part. Writes summary.json (the filter's counts, per window and model the coefficients,
/// what was held, hold-out R² and RMSE), fits.csv, rop_models.json (read by `derrick optimize`),
/// plots of ROP against depth, of the log residuals and of the hold-out R², and report.md.
///
///   [data]    file, units = {...}, and the channel names: depth, wob, rotary_speed, rop,
///             flow and pump_pressure (optional: the jet-force proxy of f8)
///   [filter]  min_wob = "2 klb", min_rotary_speed = "20 rpm", min_rop = "2 ft/h", max_rop = "400 ft/h",
///             min_flow = "100 gpm" (the off-bottom rule: see docs/drilling_optimization.md)
///   [fit]     models = [...], window = "1000 ft", holdout = 0.25, min_samples = 50, loss = "cauchy",
///             loss_scale = 0.3, bit_diameter = "8.75 in", mud_weight = "9 ppg"
int RunFitRopJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

std::string FitRopHelp();

}  // namespace derrick::app
