// libFuzzer target: a `derrick observers` job file, read as RunObserversJob reads it before it
// runs (fuzz/job_fuzz.h): ReadSimulateSpec, ReadObserverSpec, CheckAllKeysUsed, the job's own
// checks (torsional plant, one top-drive controller at most) and EnumerateCases. Nothing is simulated.

#include "fuzz/job_fuzz.h"
#include "observers/observer_spec.h"
#include "simulate/simulate_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    const JobTable root = job.root();
    SimulateSpec spec = ReadSimulateSpec(root);
    ReadObserverSpec(root);
    job.CheckAllKeysUsed();
    // As RunObserversJob (apps/observers/observers_job.cc), before its output folder.
    if (spec.plant != "torsional") root.Table("plant").Fail("type", "the observers job runs the torsional plant");
    if (!spec.drawworks.empty() || spec.top_drive.size() > 1) root.Fail({}, "one [controller.top_drive] at most");
    spec.log_states = true;
    EnumerateCases(spec);
  });
}
