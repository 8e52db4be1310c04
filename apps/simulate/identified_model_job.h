#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "job/run_options.h"
#include "derrick/sim/signal.h"
#include "job/model_json.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"

namespace derrick::app {

/// True when the job's [plant] is type = "identified": a model of `derrick identify` run as the
/// plant, instead of derrick's physical models.
bool IsIdentifiedPlantJob(const JobFile& job);

/// `derrick simulate` of an identified model (OE, Hammerstein–Wiener, Wiener–Hammerstein, NARX or
/// nonlinear state space, from a models.json): the model runs free from rest at its own sample time,
/// driven by the [scenario] input signal (sampled at the sample instants, held between them, as the
/// logs it was fitted to were). A model of several channels (MIMO NARX or nlss) takes one signal per
/// input, `inputs = { <input name> = <signal>, ... }`, and gives every output. Writes summary.json,
/// timeseries.csv, a response figure per output (--plots) and report.md, all or nothing.
///
///   name = "prototype_model"
///   [plant]
///   type = "identified"
///   model_file = "out/identify_prototype/models.json"   # relative to the job file
///   model = "oe221_case1"
///   [simulation]
///   duration = 20.0                                      # s
///   [scenario]
///   input = { type = "sine", amplitude = 0.2, frequency = 0.2 }   # in the model's input unit
///
/// The model is open loop (its own input to its own output). A model identified in closed loop
/// (the thesis's case 1: speed reference to speed) already includes its controller.
int RunIdentifiedModelJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

/// What RunIdentifiedModelJob reads and checks before it runs (the model, the input signal, the
/// sample count and the resource check), for the job and for the job-file fuzzer. Throws InputError.
struct IdentifiedModelJobSpec {
  std::string name, description;
  std::filesystem::path model_file;
  std::string model_name;
  IdentifiedModelEntry entry;
  std::vector<ModelChannel> inputs, outputs;  ///< the model's channels (units "1" where it has none)
  std::vector<sim::Signal> input_signals;      ///< one per input
  double duration = 0, sample_time = 0, samples = 0;  ///< s, s, count
  double state_bound = 1e12;  ///< [simulation] state_bound: an output beyond it is an unstable model
  std::string model_where;    ///< the place of [plant] model_file, for a model that proves unstable
  ResourceLimits limits;
  ResourceEstimate estimate;
};
IdentifiedModelJobSpec ReadIdentifiedModelJob(const JobFile& job, const RunOptions& options = {});

std::string IdentifiedPlantHelp();

}  // namespace derrick::app
