#include "job/job_summary.h"

#include "derrick/solvers/distributed.h"

#include "support/summary.h"

namespace derrick::app {

nlohmann::json NewJobSummary(std::string_view job_name, std::string_view subcommand, const JobFile& job) {
  nlohmann::json summary = NewSummary(job_name, subcommand, job.path(), job.text());
  if (!job.overrides().empty()) summary["overrides"] = job.overrides();
  return summary;
}

void AddClusterTraffic(nlohmann::json& summary) {
  namespace dist = solvers::distributed;
  if (!dist::Active()) return;
  const dist::TrafficCounters t = dist::Traffic();
  summary["cluster"] = {{"ranks", dist::Size()},
                        {"distributed_evaluations", t.evaluations},
                        {"rank0_messages_sent", t.messages_sent},
                        {"rank0_messages_received", t.messages_received},
                        {"rank0_bytes_sent", t.bytes_sent},
                        {"rank0_bytes_received", t.bytes_received}};
}

}  // namespace derrick::app
