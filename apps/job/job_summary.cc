#include "job/job_summary.h"

#include "support/summary.h"

namespace derrick::app {

nlohmann::json NewJobSummary(std::string_view job_name, std::string_view subcommand, const JobFile& job) {
  nlohmann::json summary = NewSummary(job_name, subcommand, job.path(), job.text());
  if (!job.overrides().empty()) summary["overrides"] = job.overrides();
  return summary;
}

}  // namespace derrick::app
