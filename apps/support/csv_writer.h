#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace derrick::app {

/// One column of a time-series table: a signal name, its unit and one value per sample.
struct Column {
  std::string name;  ///< e.g. "bit_speed"; snake_case keeps the files easy to use from scripts.
  std::string unit;  ///< e.g. "rad/s"; "1" for dimensionless; empty means "no unit" (see below).
  std::vector<double> values;
};

/// Writes `columns` as CSV (RFC 4180, "\n" line ends) to `out`:
///
///   time [s],bit_speed [rad/s]
///   0,0
///   1e-05,0.0001234567891
///
/// The header cell is "name [unit]", or just "name" when the unit is empty. Values are written
/// with 10 significant digits (%.10g, locale-independent, see FormatNumber), NaN as "nan" and
/// infinities as "inf"/"-inf", which pandas, numpy, MATLAB and derrick's own reader all accept.
/// A header cell containing ',', '"' or a line break is quoted as RFC 4180 prescribes.
///
/// Throws std::invalid_argument if there are no columns, a name is empty, or the columns differ
/// in length (a programming error: the logger records all signals at the same instants).
void WriteCsv(std::ostream& out, const std::vector<Column>& columns);

/// As above, into `path`, atomically (temporary file + rename; see WriteFileAtomically). Throws
/// std::runtime_error on an I/O error.
void WriteCsv(const std::filesystem::path& path, const std::vector<Column>& columns);

/// The header cell for one column: "name [unit]", quoted if necessary.
std::string CsvHeaderCell(const Column& column);

/// While it lives, every WriteCsv of the process writes `significant_digits` digits instead of 10.
/// For a program that embeds the jobs and reads their CSVs back (the Python module: 17 digits, so
/// that the arrays it returns are the simulation's doubles exactly); the command-line program
/// never uses it. Process-wide: such a program runs one job at a time. Not nestable across threads.
class ScopedCsvDigits final {
 public:
  explicit ScopedCsvDigits(int significant_digits);
  ~ScopedCsvDigits();
  ScopedCsvDigits(const ScopedCsvDigits&) = delete;
  ScopedCsvDigits& operator=(const ScopedCsvDigits&) = delete;

 private:
  int previous_;
};

}  // namespace derrick::app
