// libFuzzer target: a `derrick fit-rop` job file, read as RunFitRopJob reads it before it fits
// (fuzz/job_fuzz.h): ReadFitRopSpec, which reads the [data] log and its columns, [filter], [fit],
// [solver] and [fit.bounds.<model>], checks them against the log and calls CheckAllKeysUsed.
// No model is fitted.

#include "fuzz/job_fuzz.h"
#include "rop/fit_rop_job.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return derrick::fuzz::FuzzJob(data, size, [](const derrick::app::JobFile& job) { derrick::app::ReadFitRopSpec(job); });
}
