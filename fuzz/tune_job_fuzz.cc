// libFuzzer target: a `derrick tune` job file, read as RunTuneJob reads it before it runs
// (fuzz/job_fuzz.h): ReadTuneSpec, ReadResourceLimits, CheckAllKeysUsed and the resource check.
// The solver is not run.

#include "fuzz/job_fuzz.h"
#include "job/resource_estimate.h"
#include "tune/tune_job.h"
#include "tune/tune_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    const TuneSpec spec = ReadTuneSpec(job.root());
    const ResourceLimits limits = ReadResourceLimits(job.root(), RunOptions{});
    job.CheckAllKeysUsed();
    // As RunTuneJob (apps/tune/tune_job.cc): the estimate points at the longest scenario.
    std::string where = job.path().string();
    double longest = 0;
    for (const JobTable& s : job.root().TableArray("scenario")) {
      if (s.Has("duration") && s.Number("duration") > longest) longest = s.Number("duration"), where = s.Where("duration");
    }
    CheckResources(EstimateTuneResources(spec, 1, where), limits, job.path().string());
  });
}
