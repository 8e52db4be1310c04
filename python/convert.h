#pragma once

// Conversions between Python values and what the jobs take and give (docs/python.md, "Data"):
//   a job as a dict        → TOML text, for JobFile::Parse (the CLI's own reader, strict keys);
//   in-memory tables       → CSV text with unit headers, for ScopedInMemoryTables (experiment_spec.h);
//   nlohmann::json          → dict, list, float, int, str, bool, None (summary.json, models.json);
//   a job's CSV time series → {"name [unit]": numpy.ndarray} (the header cells as keys).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

namespace derrick::python {
namespace py = pybind11;

/// An in-memory table found in a job dict: the file name the TOML text now names in its place,
/// relative to the job's folder, and the table as CSV text.
struct InMemoryTable {
  std::string file;
  std::string csv;
};

/// A job dict as TOML text. Nested dicts become tables, lists of dicts arrays of tables, NumPy
/// scalars and arrays numbers and lists; floats are written so that they read back to the same
/// double. A value under a key named `file` that is a table of columns (see TableToCsv) is taken
/// out: `tables` receives it and the TOML names "python-memory/<key path>.csv" instead. Throws
/// py::value_error naming the key for a value TOML cannot hold (None, an object).
std::string DictToToml(const py::dict& job, std::vector<InMemoryTable>* tables);

/// True for what DictToToml and the `files=` argument take as a table: a mapping of column name →
/// 1-D array (a dict, a pandas DataFrame), or a 2-D array.
bool IsTable(py::handle value);

/// A table as CSV text (io::ReadCsvDataset's format, values to the last bit):
///   {"time [s]": t, "u [N.m]": u}  or  {"u": (u, "N.m")}   one column each, equal lengths;
///   a 2-D array (rows × columns): no header line, so the job gives header = ["time [s]", ...].
/// `where` names it in errors (py::value_error).
std::string TableToCsv(py::handle table, const std::string& where);

py::object JsonToPython(const nlohmann::json& value);

/// Every *.csv of `folder`, by file stem: {"timeseries": {"time [s]": array, ...}}. Columns that
/// are not numbers (a sweep's string keys) stay lists of str.
py::dict ReadCsvFolder(const std::filesystem::path& folder);

/// The shortest text that reads back as the same double (TOML and CSV alike): "0.1", "1e-05", "inf", "nan".
std::string FormatDouble(double value);

}  // namespace derrick::python
