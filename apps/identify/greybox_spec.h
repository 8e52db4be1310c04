#pragma once

// A grey-box identify job as data: the [greybox] table (the model: the torsional rig's law family,
// derrick's hoist, or equations written in the job; its parameters, inputs, outputs, initial
// states) and the experiments, read, loaded, preprocessed and checked, and the records the fit
// runs on. RunGreyBoxJob (greybox_job.h) fits and writes; the fuzz target reads through here.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/greybox_fit.h"
#include "derrick/identification/torsional_rig_model.h"
#include "derrick/io/dataset.h"
#include "derrick/io/spike_repair.h"
#include "derrick/solvers/bounded_parameter.h"
#include "job/job_table.h"

namespace derrick::app {

struct OutputMap {
  std::string channel;  ///< "" = not measured
  double noise = 0;     ///< SI; 0 = from the data (1/std weighting)
};

struct StateSpec {
  enum class How { kFit, kData, kValue } how = How::kFit;
  double value = 0;
  solvers::BoundedParameter bounds;  ///< for kFit
};

struct GreyBoxExperiment {
  std::string name, role;
  std::map<std::string, std::string> channels;  ///< this experiment's column for a model quantity
  io::Dataset data;
  std::vector<io::SpikeRepairReport> spikes;
};

struct LawSpec {
  identification::BitLaw law = identification::BitLaw::kKarnopp;  ///< the torsional rig's (unused by an expression model)
  identification::BitLawScaling scaling = identification::BitLawScaling::kConstant;
  std::string label;  ///< "stribeck", "stribeck*wob"
  std::unique_ptr<identification::GreyBoxModel> model;
  nlohmann::json source;  ///< what rebuilds the model from models.json (greybox_model_json.h)
  std::vector<solvers::BoundedParameter> parameters;
  std::vector<bool> free;
};

struct GreyBoxJob {
  std::string name, description;
  std::string rig_preset;  ///< model = "hoist": the rig the free keys override
  double pipes = 0;
  int substeps = 1, skip = 0, init_samples = 0, starts = 1, max_iterations = 100;
  std::uint64_t seed = 1;
  double stick_threshold = 0;  ///< rad/s
  double split = 0;            ///< s: estimation records fitted as windows of this length (0: whole)
  int monte_carlo = 0;         ///< parametric-bootstrap refits per law (0: linearised intervals only)
  std::vector<std::string> inputs;  ///< per model input: its channel ("" = zero)
  std::vector<OutputMap> outputs;   ///< per model output
  std::vector<StateSpec> states;    ///< per model state
  std::vector<LawSpec> laws;
  std::vector<GreyBoxExperiment> experiments;
};


/// Reads the job, loads and preprocesses every experiment. Throws InputError at the key.
GreyBoxJob ReadGreyBoxJob(const JobFile& job);

/// An experiment as the model's record: its inputs, measured outputs and initial states.
identification::GreyBoxRecord RecordOf(const GreyBoxJob& g, const GreyBoxExperiment& e);

/// An estimation record cut into windows of `split` seconds (the whole record without split).
std::vector<identification::GreyBoxRecord> SplitRecord(const GreyBoxJob& g, const identification::GreyBoxRecord& r);

}  // namespace derrick::app
