// libFuzzer target: a `derrick simulate` job file, read as RunSimulateJob reads it before it runs
// (fuzz/job_fuzz.h). Physical plants: ReadSimulateSpec, ReadResourceLimits, CheckAllKeysUsed,
// EnumerateCases and the resource check. An identified plant ([plant] type = "identified"): the
// reading of RunIdentifiedModelJob (the model file, the input signal, the sample count it refuses),
// mirrored here because it is inline there.

#include <cmath>

#include "fuzz/job_fuzz.h"
#include "identify/model_json.h"
#include "job/resource_estimate.h"
#include "job/signal_spec.h"
#include "simulate/identified_model_job.h"
#include "simulate/simulate_job.h"
#include "simulate/simulate_spec.h"

namespace {

using namespace derrick::app;

void ReadIdentifiedPlantJob(const JobFile& job) {
  const JobTable root = job.root();
  ReadFileSafeName(root, "name");
  root.String("description", "");
  const JobTable plant = root.Table("plant");
  plant.Choice("type", {"identified"}, "identified");
  const std::filesystem::path model_file = plant.InputFile("model_file");
  const std::string model_name = plant.String("model");
  const JobTable simulation = root.Table("simulation");
  const double duration = simulation.Positive("duration");
  const JobTable scenario = root.Table("scenario");
  IdentifiedModelEntry entry;
  try {
    entry = ReadIdentifiedModel(model_file, model_name);
  } catch (const derrick::InputError& e) {
    plant.Fail("model_file", e.what());
  }
  const std::string in_unit = entry.input.unit.empty() ? "1" : entry.input.unit;
  ReadSignal(scenario, "input", in_unit);
  job.CheckAllKeysUsed();
  const double steps = std::floor(duration / SampleTimeOf(entry.model) + 1e-9) + 1.0;
  if (steps > 1e8) simulation.Fail("duration", "too many samples");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    if (IsIdentifiedPlantJob(job)) return ReadIdentifiedPlantJob(job);
    const SimulateSpec spec = ReadSimulateSpec(job.root());
    const ResourceLimits limits = ReadResourceLimits(job.root(), RunOptions{});
    job.CheckAllKeysUsed();
    const std::vector<CaseSpec> cases = EnumerateCases(spec);
    CheckResources(EstimateSimulateResources(spec, cases, job.root()), limits, job.path().string());
  });
}
