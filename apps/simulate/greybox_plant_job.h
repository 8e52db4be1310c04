#pragma once

// `derrick simulate` of a grey-box model fitted by `derrick identify` ([greybox] jobs): the
// physical model (the torsional rig with its fitted bit law, derrick's hoist with fitted rig
// parameters, or equations written in a job) rebuilt from models.json with its fitted
// parameters, run free with RK4 from its fitted initial state (or one the job gives), driven by a
// signal per model input.
//
//   name = "rig_stribeck"
//   [plant]
//   type = "identified"
//   model_file = "../out/identify_stick_slip_rig/models.json"   # relative to the job file
//   model = "torsional_rig/stribeck"
//   initial_state = { twist = 0.0, bit_speed = 0.0 }           # optional; SI; default: the fitted one
//   [simulation]
//   duration = 20.0          # s
//   sample_time = 0.001      # s; optional, default: the data's the model was fitted on
//   substeps = 1             # RK4 steps per sample; optional, default: the fit's
//   [scenario.inputs]        # one signal per model input, in its unit; an input not named is zero
//   top_speed = { type = "constant", value = 60.0, unit = "rpm" }
//
// Writes timeseries.csv (time, inputs, outputs), a figure per output, summary.json and report.md,
// all or nothing; a model with a bit_speed output also gets its limit-cycle figures (period,
// stick fraction, peak bit speed), as identify reports them.

#include <nlohmann/json.hpp>

#include "job/job_table.h"
#include "job/run_options.h"

namespace derrick::app {

/// True when [plant] names a grey-box entry of a models.json (false when the file cannot be read:
/// the identified-model job then reports it).
bool IsGreyBoxPlantJob(const JobFile& job);

int RunGreyBoxPlantJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary = nullptr);

std::string GreyBoxPlantHelp();

}  // namespace derrick::app
