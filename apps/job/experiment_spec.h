#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "derrick/io/dataset.h"
#include "derrick/io/spike_repair.h"
#include "job/job_table.h"

namespace derrick::app {

/// One [[experiment]] of an identify job: a logged (or generated) dataset, preprocessed, and the
/// channels that are the model's input and output.
///
///   [[experiment]]
///   name = "case1"; role = "estimation" | "validation"; group = "case1" (models are fitted per group)
///   generate = "prototype_case1" | "prototype_case2"    # derrick's prototype model (10.4.2), or
///   file = "log.csv"; format = "auto" | "csv" | "las" | "witsml" | "mat"; log = "GenTime" or log_number = 2 (WITSML)
///   index_column = "time" (CSV, MAT); sample_time = 0.02 (s, when the file has no time index)
///   units = {u = "V", "ROP(1 ft)" = "ft/h"} (any format: a column's unit, replacing the file's)
///   input = "motor_torque_reference"; output = "hook_speed"   (or inputs = [...], outputs = [...]: MIMO)
///   segment = [from, to] (index units, SI); nulls = "interpolate" | "remove" | "fail";
///   resample = 0.02 (s); detrend = "none" | "mean" | "linear"
///   [[experiment.spikes]] channel = "Input Speed"; below = 0.0 (the repair: io::RepairSpikes)
struct ExperimentSpec {
  std::string name;
  std::string role = "estimation";
  std::string group = "data";  ///< models are fitted and validated per group (e.g. the two cases of 10.4.2)
  io::Dataset data;  ///< after preprocessing: uniform, no nulls in input and output
  std::string input, output;  ///< the first of inputs and outputs: what single-channel models map
  /// Every input and output channel: `inputs = [...]` and `outputs = [...]` for a multi-channel
  /// (MIMO) model, or the one `input` and `output`.
  std::vector<std::string> inputs, outputs;
  std::vector<io::SpikeRepairReport> spikes;  ///< per [[experiment.spikes]]
};

/// The preprocessing of an experiment's table on a loaded dataset, on the channels a job uses:
/// [[experiment.spikes]] (on the whole record, keeping the integral: io::RepairSpikes), segment,
/// nulls, resample, sample_time, detrend. Returns the spike reports. Throws InputError at the key.
std::vector<io::SpikeRepairReport> PrepareDataset(const JobTable& t, io::Dataset& d,
                                                  const std::vector<std::string>& channels);

/// Reads, loads and preprocesses every [[experiment]]. Files are relative to the job file.
/// Throws InputError naming the key or the file and row.
std::vector<ExperimentSpec> ReadExperiments(const JobTable& root);

/// The key that sets an experiment's time step, to blame for it: sample_time where given, else a
/// generated log's log_interval, else the file (its time column or rate).
inline const char* TimeStepKey(const JobTable& t) {
  return t.Has("sample_time") ? "sample_time" : t.Has("generate") ? (t.Has("log_interval") ? "log_interval" : "generate") : "file";
}

/// What a record's data are called on a figure: "measured", or "simulated log" for a dataset derrick
/// generated (generate = "prototype_case2"), which a figure must not present as a measurement.
inline std::string DataLabel(const io::Dataset& d) { return d.generated ? "simulated log (derrick's model)" : "measured"; }

/// The dataset a job table names, without preprocessing: generate = "prototype_case1" | …, or file =
/// (relative to the job file) with format, units = {column = "unit"} (every format: a CSV column, a
/// LAS or WITSML curve mnemonic or a MAT variable, and the unit replaces the file's), index_column
/// and sample_time (CSV, MAT), log or log_number (WITSML). Shared by the identify and fit-rop jobs.
///
/// A column whose unit derrick does not know (WITSML "Euc", a CSV "ROP(1 ft)") does not stop the
/// file from being read: it is kept unconverted (io::Channel::unit_unknown), and only a job that
/// uses it fails, in UseChannel. A file with fewer than 2 rows is an InputError at `file`.
io::Dataset LoadDataset(const JobTable& t);

/// The column `name` of `data`, which the job key `key` of `t` names, checked for use as a signal:
/// a channel, or with `allow_index` the log's index by its name (io::Dataset::Column: a LAS DEPT,
/// a WITSML index curve). Throws InputError at the key, naming the file, when there is no such
/// column, when derrick does not know its unit (naming the curve and the unit, and saying how to
/// give one with units = {...}), or, with `expected_si`, when its unit measures another quantity
/// ("kg" where "N" is expected). A column without any unit is taken to be in SI already.
io::Channel UseChannel(const JobTable& t, std::string_view key, const std::string& name, const io::Dataset& data,
                       std::string_view expected_si = {}, bool allow_index = false);

/// Tables handed over in memory instead of files (the Python module's NumPy arrays, python/): while
/// a ScopedInMemoryTables lives on the calling thread, a CSV `file =` whose path, resolved against
/// the job file and lexically normalised, is a key of `tables` is parsed from the CSV text it maps
/// to (io::ParseCsvDataset: the same options, units and messages, the path naming it) instead of
/// being read from disk. Every other file is read as usual. Only the installing thread sees them.
class ScopedInMemoryTables final {
 public:
  explicit ScopedInMemoryTables(const std::map<std::filesystem::path, std::string>* tables);
  ~ScopedInMemoryTables();
  ScopedInMemoryTables(const ScopedInMemoryTables&) = delete;
  ScopedInMemoryTables& operator=(const ScopedInMemoryTables&) = delete;

 private:
  const std::map<std::filesystem::path, std::string>* previous_;
};

/// The help text of [[experiment]].
std::string ExperimentHelp();

}  // namespace derrick::app
