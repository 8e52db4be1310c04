#pragma once

// What a job will need, estimated from its spec before it runs, and the limits it must stay under
// (issue 13, item 5): a job that would exhaust the machine (a 1 TB log, an observer of 100 000
// sections, a 1e5-s tune at dt = 1e-5) is refused with exit 2 and says what it would need, instead
// of running into std::bad_alloc or for days. The limits have defaults a workstation can take and
// are raised per job (`[resources]` table) or per run (--max-memory, --max-steps), the run winning.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"

namespace derrick::app {

struct ResourceEstimate {
  struct Allocation {
    std::string what;
    double bytes = 0;
    std::string where;  ///< the job key that sets its size ("file:line:col: [table.key]"), if one does
  };
  std::vector<Allocation> allocations;  ///< the large ones, held at the same time (the peak)
  double steps = 0;                     ///< plant integration steps of the whole job, worst case
  double flops = 0;                     ///< dense linear algebra (factorisations, Riccati), operations
  std::string steps_where, flops_where; ///< the keys that set them, as `where` above
  std::string flops_what;               ///< what the dense algebra is, for the message

  void Add(std::string what, double bytes, std::string where = {}) {
    allocations.push_back({std::move(what), bytes, std::move(where)});
  }
  double memory_bytes() const;
};

struct ResourceLimits {
  static constexpr double kDefaultMemory = 8.0 * 1024 * 1024 * 1024;  ///< 8 GiB
  static constexpr double kDefaultSteps = 1e11;  ///< about 2 h of RK4 at 60 ns a step
  static constexpr double kDefaultFlops = 1e13;  ///< about 1 h of dense algebra on one core
  double max_memory_bytes = kDefaultMemory;
  double max_steps = kDefaultSteps;
  double max_flops = kDefaultFlops;
  ResourceEstimate* estimate_only = nullptr;  ///< RunOptions::estimate_only
};

/// Thrown by CheckResources in a run with RunOptions::estimate_only, once the estimate is stored:
/// not an error (no std::exception), the end of a look ahead.
struct ResourcesEstimated {};

/// The limits of a run: the job's optional `[resources]` (max_memory = "16 GiB" or bytes, max_steps,
/// max_flops), overridden by the command line's values when they are > 0.
ResourceLimits ReadResourceLimits(const JobTable& root, const RunOptions& options);

/// "16 GiB", "512MiB", "2e9" (bytes), "3 GB": a memory size in bytes. Throws InputError naming `where`.
double ParseMemorySize(const std::string& text, const std::string& where);

/// Throws InputError (exit 2) naming the key that sets the largest excess (else the job file
/// `job`), what exceeds which limit, what it would need, its largest parts, and how to raise it.
/// Within the limits, in a run with estimate_only, the job's `complete` estimate (the last check
/// of its reading, not an early one on part of it) is stored and ResourcesEstimated thrown.
void CheckResources(const ResourceEstimate& estimate, const ResourceLimits& limits, const std::string& job,
                    bool complete = true);

/// summary.json's "resources": the estimate, its parts and the limits.
nlohmann::json ResourceJson(const ResourceEstimate& estimate, const ResourceLimits& limits);

/// "12.3 GiB", "870 MiB", "4 kiB": for messages.
std::string FormatBytes(double bytes);

}  // namespace derrick::app
