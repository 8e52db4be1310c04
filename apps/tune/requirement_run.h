#pragma once

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "job/job_table.h"
#include "support/output_directory.h"
#include "tune/tune_spec.h"

namespace derrick::app {

/// The [requirements] method of `derrick tune`: the step-response bounds of 5.2 / Table 10.2 met
/// with NLopt (COBYLA, BOBYQA, ISRES, CRS2 + COBYLA) or Ipopt (smooth envelope). Writes the same
/// outputs as the least-squares method plus the requirement table; returns 0 when every
/// requirement is met (checked on a fresh simulation), 1 otherwise.
int RunRequirementTuning(const TuneSpec& spec, const JobFile& job, const RunOptions& options,
                         const std::filesystem::path& out, const nlohmann::json& resources, nlohmann::json* summary_out);

}  // namespace derrick::app
