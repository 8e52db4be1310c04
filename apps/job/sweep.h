#pragma once

// [sweep]: one job run over a grid or a list of values of any of its keys, each run a case of
// the same subcommand, in parallel threads, collected into one table (sweep.csv, summary.json, a
// figure per collected number, report.md, a headline on the terminal). The basis of running
// studies on a cluster later (issue 19).
//
//   [sweep]
//   grid = { "rig.pipes" = [50, 100, 150], "controller.drawworks.kp" = [1.0, 2.0] }   # every combination
//   # or list = { "a.b" = [1, 2, 3], "c" = ["x", "y", "z"] }                        # the i-th of each together
//   collect = ["cases.0.hoist_loop.ise", "solver.final_cost"]   # summary.json paths: dots, array indices
//
// Each case is the job without [sweep], with its values set as --set would set them. Cases run
// quietly, without figures, into temporary folders that are removed once their summary is read.
// A case with bad input (exit 2) makes the sweep bad input, naming the case, and nothing is
// written; a case that fails (exit 1, e.g. a solver that did not converge) is recorded as such,
// and the sweep then exits 1 after writing everything.

#include <functional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "job/job_table.h"
#include "job/run_options.h"

namespace derrick::app {

/// A subcommand's job runner: RunSimulateJob, RunTuneJob, ...
using JobRunner = std::function<int(const JobFile&, const RunOptions&, nlohmann::json*)>;

bool HasSweep(const JobFile& job);

/// Runs every case of the job's [sweep] with `run`, `options.threads` cases at a time (each case
/// on one thread), and writes the sweep's outputs to --out (default out/<job name>/).
int RunSweep(const JobFile& job, std::string_view subcommand, const JobRunner& run, const RunOptions& options,
             nlohmann::json* summary = nullptr);

std::string SweepHelp();

}  // namespace derrick::app
