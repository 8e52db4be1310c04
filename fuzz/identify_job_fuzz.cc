// libFuzzer target: a `derrick identify` job file, read and checked as RunIdentifyJob reads and
// checks it before it fits anything (fuzz/job_fuzz.h): ReadIdentifyJob, the [identify] settings,
// the experiments (loaded or generated and preprocessed), the models, CheckAllKeysUsed, the
// resource estimate and the checks before the output folder. No model is fitted.
//
// A job with a [greybox] table goes to CheckGreyBoxJob (greybox_job.h), as RunIdentifyJob sends it.
// ReadIdentifyJob is file-local in identify_job.cc; that file is compiled into this target (its two
// external functions renamed, so they cannot clash with derrick_app's) so that the fuzzer runs the
// very code the subcommand runs.

#define RunIdentifyJob FuzzCopyOfRunIdentifyJob
#define IdentifyHelp FuzzCopyOfIdentifyHelp
#include "identify/identify_job.cc"
#undef RunIdentifyJob
#undef IdentifyHelp

#include "fuzz/job_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    // RunIdentifyJob's dispatch: a [greybox] job is read by the grey-box reader.
    if (job.root().Has("greybox")) {
      CheckGreyBoxJob(job);
    } else {
      ReadIdentifyJob(job, RunOptions{});
    }
  });
}
