// libFuzzer target: a `derrick simulate` job file, read as RunSimulateJob reads it before it runs
// (fuzz/job_fuzz.h). Physical plants: ReadSimulateSpec, ReadResourceLimits, CheckAllKeysUsed,
// EnumerateCases and the resource check. An identified plant ([plant] type = "identified"):
// ReadIdentifiedModelJob, what RunIdentifiedModelJob reads (the model file, the input signal, the
// sample count it refuses, the resource check).

#include "fuzz/job_fuzz.h"
#include "job/resource_estimate.h"
#include "simulate/identified_model_job.h"
#include "simulate/simulate_job.h"
#include "job/simulate_spec.h"

using namespace derrick::app;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    if (IsIdentifiedPlantJob(job)) {
      ReadIdentifiedModelJob(job);
      return;
    }
    const SimulateSpec spec = ReadSimulateSpec(job.root());
    const ResourceLimits limits = ReadResourceLimits(job.root(), RunOptions{});
    job.CheckAllKeysUsed();
    const std::vector<CaseSpec> cases = EnumerateCases(spec);
    CheckResources(EstimateSimulateResources(spec, cases, job.root()), limits, job.path().string());
  });
}
