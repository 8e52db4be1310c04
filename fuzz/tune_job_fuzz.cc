// libFuzzer target: a `derrick tune` job file, read as RunTuneJob reads it before it runs
// (fuzz/job_fuzz.h): ReadTuneSpec and CheckAllKeysUsed. The solver is not run.

#include "fuzz/job_fuzz.h"
#include "tune/tune_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return derrick::fuzz::FuzzJob(data, size, [](const derrick::app::JobFile& job) {
    derrick::app::ReadTuneSpec(job.root());
    job.CheckAllKeysUsed();
  });
}
