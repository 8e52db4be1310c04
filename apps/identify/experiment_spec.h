#pragma once

#include <string>
#include <vector>

#include "derrick/io/dataset.h"
#include "job/job_table.h"

namespace derrick::app {

/// One [[experiment]] of an identify job: a logged (or generated) dataset, preprocessed, and the
/// channels that are the model's input and output.
///
///   [[experiment]]
///   name = "case1"; role = "estimation" | "validation"; group = "case1" (models are fitted per group)
///   generate = "prototype_case1" | "prototype_case2"    # derrick's prototype model (10.4.2), or
///   file = "log.csv"; format = "auto" | "csv" | "las" | "witsml" | "mat"; log = "GenTime" (WITSML)
///   index_column = "time" (CSV); sample_time = 0.02 (s, when the file has no time index)
///   input = "motor_torque_reference"; output = "hook_speed"
///   segment = [from, to] (index units, SI); nulls = "interpolate" | "remove" | "fail";
///   resample = 0.02 (s); detrend = "none" | "mean" | "linear"
struct ExperimentSpec {
  std::string name;
  std::string role = "estimation";
  std::string group = "data";  ///< models are fitted and validated per group (e.g. the two cases of 10.4.2)
  io::Dataset data;  ///< after preprocessing: uniform, no nulls in input and output
  std::string input, output;
};

/// Reads, loads and preprocesses every [[experiment]]. Files are relative to the job file.
/// Throws InputError naming the key or the file and row.
std::vector<ExperimentSpec> ReadExperiments(const JobTable& root);

/// The dataset a job table names, without preprocessing: generate = "prototype_case1" | …, or file =
/// (relative to the job file) with format, units = {column = "unit"} (CSV), index_column, sample_time,
/// log (WITSML). Shared by the identify and fit-rop jobs.
io::Dataset LoadDataset(const JobTable& t);

/// The help text of [[experiment]].
std::string ExperimentHelp();

}  // namespace derrick::app
