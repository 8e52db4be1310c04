#pragma once

// The start of every subcommand's summary.json for a job: support/summary.h's fields (version,
// job name and file, the file's SHA-256, time) and the job's --set overrides, which with the
// file's hash say exactly what ran.

#include <string_view>

#include <nlohmann/json.hpp>

#include "job/job_table.h"

namespace derrick::app {

nlohmann::json NewJobSummary(std::string_view job_name, std::string_view subcommand, const JobFile& job);

/// Under an MPI launch whose solves were shared (derrick/solvers/distributed.h): summary["cluster"]
/// with the ranks and what rank 0 sent and received (messages, bytes, distributed evaluations).
/// Nothing otherwise, so a one-process summary is unchanged.
void AddClusterTraffic(nlohmann::json& summary);

}  // namespace derrick::app
