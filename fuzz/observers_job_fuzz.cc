// libFuzzer target: a `derrick observers` job file, read as RunObserversJob reads it before it
// runs (fuzz/job_fuzz.h): ReadSimulateSpec, ReadObserverSpec, ReadResourceLimits, CheckAllKeysUsed,
// the job's own checks (torsional plant, one top-drive controller at most), EnumerateCases and the
// resource check (apps/observers/observers_job.cc, mirrored here). Nothing is simulated.

#include "fuzz/job_fuzz.h"
#include "job/resource_estimate.h"
#include "observers/observer_spec.h"
#include "job/simulate_spec.h"

namespace derrick::app {
// Defined in observers_job.cc, which has no header for it.
ResourceEstimate EstimateObserversResources(const SimulateSpec& spec, const ObserverSpec& obs,
                                            const std::vector<CaseSpec>& cases, const JobTable& root);
}  // namespace derrick::app

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    const JobTable root = job.root();
    SimulateSpec spec = ReadSimulateSpec(root);
    const ObserverSpec obs = ReadObserverSpec(root);
    const ResourceLimits limits = ReadResourceLimits(root, RunOptions{});
    job.CheckAllKeysUsed();
    if (spec.plant != "torsional") root.Table("plant").Fail("type", "the observers job runs the torsional plant");
    if (!spec.drawworks.empty() || spec.top_drive.size() > 1) root.Fail({}, "one [controller.top_drive] at most");
    spec.log_states = true;
    const std::vector<CaseSpec> cases = EnumerateCases(spec);
    CheckResources(EstimateObserversResources(spec, obs, cases, root), limits, job.path().string());
  });
}
