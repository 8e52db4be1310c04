#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "derrick/identification/rop_fit.h"
#include "derrick/io/dataset.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"

namespace derrick::app {

/// `derrick fit-rop JOB.toml`: fits rate-of-penetration models (Bourgoyne–Young, Bingham, Warren;
/// identification/rop_fit.h) to a drilling log over depth windows, each validated on its held-out
/// deepest part. Writes summary.json (the filter's counts, per window and model the coefficients,
/// what was held, hold-out R² and RMSE), fits.csv, rop_models.json (read by `derrick optimize`),
/// plots of ROP against depth, of the log residuals and of the hold-out R², and report.md.
///
///   [data]    file, units = {...}, and the channel names: depth, wob, rotary_speed, rop,
///             flow and pump_pressure (optional: the jet-force proxy of f8); any of them may be the
///             log's index by its name (depth = "DEPT" for a LAS log)
///   [filter]  min_wob = "2 klb", min_rotary_speed = "20 rpm", min_rop = "2 ft/h", max_rop = "400 ft/h",
///             min_flow = "100 gpm" (the off-bottom rule: see docs/drilling_optimization.md)
///   [fit]     models = [...], window = "1000 ft", holdout = 0.25, min_samples = 50, loss = "cauchy",
///             loss_scale = 0.3, bit_diameter = "8.75 in", mud_weight = "9 ppg"
int RunFitRopJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

/// The off-bottom rule: a row is fitted only while the bit drills (SI).
struct OffBottomRule {
  double min_wob;
  double min_rotary_speed;
  double min_rop, max_rop;
  double min_flow;  ///< m³/s
};

/// A fit-rop job as read and checked, before anything is fitted or written: every InputError of
/// the job file and of its log (a missing column, a unit derrick does not know on a column the job
/// uses, a column in the wrong quantity, a window the log cannot fill, a non-positive bit diameter)
/// is thrown by ReadFitRopSpec, naming the job file, line and key.
struct FitRopSpec {
  std::string name, description;
  io::Dataset data;  ///< the [data] log as read
  /// The log's columns the job names, in SI (each a channel or the log's index); flow and
  /// pump_pressure are empty when the job does not name them.
  std::vector<double> depth, wob, rotary_speed, rop, flow, pump_pressure;
  OffBottomRule rule;
  std::vector<identification::RopModelKind> models;
  double window;                  ///< m, > 0, and at most one window per row of the log
  double depth_span = 0;          ///< m, deepest minus shallowest finite depth of the log
  double holdout;                 ///< fraction held out, in (0, 0.9)
  std::string holdout_mode;       ///< "deepest", or "blocks": every k-th block of block_length, k = 1/holdout
  double block_length;            ///< m
  int min_samples;
  identification::RopFitOptions fit;  ///< loss, bit diameter (> 0), solver
  double mud_weight;              ///< kg/m³, > 0
  /// [fit.bounds.<model>]: lower and upper bounds per coefficient, replacing the defaults.
  std::map<identification::RopModelKind, std::pair<std::vector<double>, std::vector<double>>> bounds;
  /// "file:line:column: [fit.min_samples]", for the errors that only the filtered log can reveal.
  std::string min_samples_where;
  std::string block_length_where;  ///< the same for [fit.block_length] (blocks that split the rows badly)
  ResourceLimits limits;      ///< [resources] and the command line
  ResourceEstimate estimate;  ///< the log held in memory and the fits' Jacobians (checked when read)
};

/// Reads and checks a fit-rop job (see FitRopSpec), including CheckAllKeysUsed. Throws InputError.
FitRopSpec ReadFitRopSpec(const JobFile& job, const RunOptions& options = {});

std::string FitRopHelp();

}  // namespace derrick::app
