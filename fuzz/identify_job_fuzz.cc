// libFuzzer target: a `derrick identify` job file, read as RunIdentifyJob reads it before it fits
// anything (fuzz/job_fuzz.h): the [identify] settings, ReadExperiments (which loads or generates
// and preprocesses each dataset), ReadModels, CheckAllKeysUsed, and the checks RunIdentifyJob makes
// before its output folder (the resource estimate, one sample time, enough samples after
// init_samples, an estimation experiment per group, init_samples for an estimated initial state).
// No model is fitted.
//
// The settings reader and the estimates are file-local in identify_job.cc; that file is compiled into this target
// (its two external functions renamed, so they cannot clash with derrick_app's) so that the
// fuzzer reads [identify] with the very code the subcommand runs. The checks after
// CheckAllKeysUsed are inline in RunIdentifyJob and are mirrored below.

#define RunIdentifyJob FuzzCopyOfRunIdentifyJob
#define IdentifyHelp FuzzCopyOfIdentifyHelp
#include "identify/identify_job.cc"
#undef RunIdentifyJob
#undef IdentifyHelp

#include "fuzz/job_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace derrick::app;
  return derrick::fuzz::FuzzJob(data, size, [](const JobFile& job) {
    // RunIdentifyJob's reading, in its order.
    const JobTable root = job.root();
    ReadFileSafeName(root, "name");
    root.String("description", "");
    const IdentifySettings settings = ReadSettings(root);
    const ResourceLimits limits = ReadResourceLimits(root, RunOptions{});
    ResourceEstimate estimate = EstimateGeneratedLogs(root);
    CheckResources(estimate, limits, job.path().string());
    const std::vector<ExperimentSpec> experiments = ReadExperiments(root);
    const std::vector<ModelSpec> models = ReadModels(root);
    job.CheckAllKeysUsed();
    AddFitResources(experiments, models, settings, estimate);
    CheckResources(estimate, limits, job.path().string());

    // Its checks before the output folder (the messages are RunIdentifyJob's business).
    double ts = 0;
    std::vector<std::string> groups;
    for (const ExperimentSpec& e : experiments) {
      if (ts == 0) ts = e.data.sample_time;
      if (std::abs(e.data.sample_time - ts) > 1e-9 * ts) throw derrick::InputError("sample times differ");
      if (std::find(groups.begin(), groups.end(), e.group) == groups.end()) groups.push_back(e.group);
    }
    std::vector<int> estimation(groups.size(), 0);
    for (const ExperimentSpec& e : experiments) {
      if (e.role != "estimation") continue;
      ++estimation[std::find(groups.begin(), groups.end(), e.group) - groups.begin()];
      e.data.Find(e.input);
      e.data.Find(e.output);
      const int rows = static_cast<int>(e.data.rows());
      if (settings.init_samples >= rows - 2 || settings.fit_skip >= rows - 2) {
        throw derrick::InputError("init_samples / fit_skip leave fewer than 2 samples");
      }
    }
    for (int n : estimation) {
      if (n == 0) throw derrick::InputError("a group has no estimation experiment");
    }
    if (settings.estimate_state) {
      for (const ModelSpec& m : models) {
        if (settings.init_samples < InitialStateSize(m)) throw derrick::InputError("init_samples too small");
      }
    }
  });
}
