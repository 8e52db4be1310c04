#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "support/plot.h"

namespace derrick::app {

struct ResourceEstimate;

/// The options every subcommand takes (DESIGN.md §6).
struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: out/<job name>/
  int threads = 1;
  bool quiet = false;
  /// --plots: the image files of every figure (OutputDirectory::Plot).
  PlotFormats plots = PlotFormats::kPng;
  /// --max-memory, --max-steps: the run's resource limits (job/resource_estimate.h); 0 = the job's
  /// [resources] or the defaults.
  double max_memory_bytes = 0;
  double max_steps = 0;
  /// --set key=value, in order (JobFile::Override).
  std::vector<std::string> overrides;
  /// A [sweep] case: its output folder is scratch, removed once its numbers are collected, and
  /// sweep.csv has its exit code. Its "not converged; see <folder>/report.md" lines are not printed:
  /// they named files that no longer exist, once per case.
  bool sweep_case = false;
  /// A [sweep]'s look ahead at a case: the job reads and checks its input, stores what it would
  /// need here at its resource check (job/resource_estimate.h) and stops there with
  /// ResourcesEstimated, having run and written nothing.
  ResourceEstimate* estimate_only = nullptr;
};

/// Exit codes of the CLI: 0 ok, 1 job failed, 2 bad input.
enum ExitCode : int { kExitOk = 0, kExitJobFailed = 1, kExitBadInput = 2 };

}  // namespace derrick::app
