#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "support/output_directory.h"

namespace derrick::app {

struct JobContext;

/// One table of a TOML job file, read strictly.
///
/// Every accessor records the key as used. After the job is read, JobFile::CheckAllKeysUsed()
/// reports the first key that nothing read, with its line and column, so a typo in a job file is
/// an error (exit 2) and never silently ignored. Every error names the file, the line, the column
/// and the dotted key, and says what was expected (DESIGN.md §5).
///
/// Quantities: a number is taken as SI; a string "3 ft/min" or a table {value = 3, unit = "ft/min"}
/// is converted to SI at this boundary, after its unit is checked against the expected SI unit.
class JobTable final {
 public:
  /// `table` is a toml::table*; it is opaque here so that only job_table.cc compiles toml++.
  JobTable(const void* table, std::string path, std::shared_ptr<JobContext> context);

  bool Has(std::string_view key) const;
  /// "file:line:column: [path.key]" for messages.
  std::string Where(std::string_view key = {}) const;
  const std::string& path() const { return path_; }
  const std::filesystem::path& file() const;

  double Number(std::string_view key) const;
  double Number(std::string_view key, double fallback) const;
  /// A number > 0 (or ≥ 0 with allow_zero).
  double Positive(std::string_view key, std::optional<double> fallback = std::nullopt, bool allow_zero = false) const;
  int64_t Integer(std::string_view key) const;
  int64_t Integer(std::string_view key, int64_t fallback) const;
  /// An integer that fits an int (a count, an order, an iteration limit): a larger one is refused
  /// at its key instead of wrapping around.
  int Int(std::string_view key, int fallback) const;
  /// A random generator's seed: an integer in 0 .. 2^32 - 1 (a negative one wrapped around to a
  /// huge seed without a word, and two different texts gave the same run).
  uint32_t Seed(std::string_view key, uint32_t fallback) const;
  bool Bool(std::string_view key, bool fallback) const;
  std::string String(std::string_view key) const;
  std::string String(std::string_view key, std::string_view fallback) const;
  /// A string naming an input file, resolved against the job file's folder (an absolute path is
  /// kept) and recorded as an input of the job (JobFile::inputs), so that no output may replace it.
  std::filesystem::path InputFile(std::string_view key) const;
  /// A string that must be one of `allowed`.
  std::string Choice(std::string_view key, const std::vector<std::string>& allowed, std::string_view fallback) const;
  /// A physical quantity in SI; `si_unit` is the expected dimension (e.g. "m/s").
  double Quantity(std::string_view key, std::string_view si_unit) const;
  double Quantity(std::string_view key, std::string_view si_unit, double fallback) const;
  /// A physical quantity in SI that must be > 0 (or ≥ 0 with allow_zero).
  double PositiveQuantity(std::string_view key, std::string_view si_unit, std::optional<double> fallback = std::nullopt,
                          bool allow_zero = false) const;
  /// Fails at `lower_key` when lower > upper: crossed limits are bad input, not an infeasible problem.
  void RequireOrdered(std::string_view lower_key, double lower, std::string_view upper_key, double upper,
                      std::string_view si_unit) const;
  std::vector<double> Numbers(std::string_view key) const;
  /// Physical quantities in SI: an array of numbers (SI), or {values = [...], unit = "klb"}.
  std::vector<double> Quantities(std::string_view key, std::string_view si_unit) const;
  std::vector<int64_t> Integers(std::string_view key) const;
  std::vector<std::string> Strings(std::string_view key) const;
  /// An array of arrays of integers (a matrix by rows, which may differ in length).
  std::vector<std::vector<int64_t>> IntegerRows(std::string_view key) const;
  /// Either a single integer or an array of integers.
  std::vector<int64_t> IntegerOrIntegers(std::string_view key, int64_t fallback) const;

  JobTable Table(std::string_view key) const;
  std::optional<JobTable> OptionalTable(std::string_view key) const;
  std::vector<JobTable> TableArray(std::string_view key) const;
  /// TableArray with at least one element: fails with `message` at `key` when it is given empty
  /// (`--set model=[]`), at this table when it is absent.
  std::vector<JobTable> NonEmptyTableArray(std::string_view key, const std::string& message) const;
  /// The keys of this table, in file order (for tables whose keys are names, like [rig.override]).
  std::vector<std::string> Keys() const;
  /// The elements of the array at `key`, each as TOML text (what `--set key=...` takes): numbers,
  /// strings, booleans and arrays; an InputError for a table element.
  std::vector<std::string> ValuesAsToml(std::string_view key) const;
  /// The value at `key`, of any type, as canonical TOML text: two values written alike (whatever
  /// their spacing and key order) give the same text, for telling repeats apart.
  std::string ValueAsToml(std::string_view key) const;
  /// The TOML type of the value at `key`: "number", "string", "table", "array", "bool", or "" if absent.
  std::string TypeOf(std::string_view key) const;

  /// Throws InputError "<where>: <message>" for this key.
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const;

 private:
  /// Fails at `key` when `text` holds a control character other than a tab or a line break;
  /// `element` ("element 2 ") says which of an array's strings.
  void CheckText(std::string_view key, const std::string& text, const std::string& element) const;
  const void* Get(std::string_view key) const;      // toml::node*
  const void* Require(std::string_view key) const;  // toml::node*, or Fail
  const void* table_;                                // toml::table*
  std::string path_;
  std::shared_ptr<JobContext> context_;
};

/// A string at `key` that names an output file or folder: letters, digits, '_', '-' or '.'.
/// Throws InputError at the key otherwise.
std::string ReadFileSafeName(const JobTable& table, std::string_view key);
std::string ReadFileSafeName(const JobTable& table, std::string_view key, std::string_view fallback);
/// ReadFileSafeName of a required key, refused when `seen` already holds it (the names of the
/// earlier tables of an array such as [[experiment]], whose files are named after them); adds it.
std::string ReadUniqueFileSafeName(const JobTable& table, std::string_view key, std::vector<std::string>& seen);

/// Where a JobFile::Override comes from: `--set` on the command line, or a [sweep] case.
enum class OverrideOrigin { kCommandLine, kSweep };

/// A parsed job file. Parse errors are InputErrors with the file, line and column.
class JobFile final {
 public:
  /// Reads `path`; throws InputError if it is missing or not valid TOML.
  static JobFile Load(const std::filesystem::path& path);
  /// Parses `text` as if it were the file `virtual_path` (the demo's embedded job).
  static JobFile Parse(std::string_view text, const std::filesystem::path& virtual_path);

  JobTable root() const;
  /// `--set key=value`: sets the dotted key (tables on the way are created; an integer segment
  /// indexes an array of tables: experiment.0.file) to the TOML value `value` (3, "text", [1, 2],
  /// {a = 1}; text that is no TOML value is taken as a string, so paths need no quotes). An
  /// InputError names the assignment. The assignment's own errors later name it instead of a line
  /// of the file, and a file name it sets is relative to the working directory, where it was typed.
  /// overrides() lists them, in order, for summary.json (NewJobSummary).
  /// OverrideOrigin::kSweep: a [sweep] case's value, written in the job file, so a file name it
  /// sets is relative to the job file as every other (it resolved against the working directory).
  void Override(const std::string& assignment, OverrideOrigin origin = OverrideOrigin::kCommandLine);
  const std::vector<std::string>& overrides() const;
  /// The dotted key an assignment "key = value" sets, as Override reads it: each part trimmed of
  /// spaces and tabs ("a . b=1" sets a.b). Empty without '='.
  static std::string OverrideKey(const std::string& assignment);
  /// A new, independent parse of the same text with the same overrides: what a sweep case starts
  /// from (nothing read so far counts as used there).
  JobFile Fresh() const;
  /// Removes a top-level key or table (a sweep case drops [sweep]).
  void Erase(std::string_view key);
  /// Throws InputError naming the first key nothing has read.
  void CheckAllKeysUsed() const;
  const std::filesystem::path& path() const;
  /// The bytes of the job file, for its hash in summary.json.
  const std::string& text() const;
  /// The job file and every file it named through JobTable::InputFile so far: what an output
  /// folder must never contain (OutputDirectory's input_paths).
  std::vector<NamedInput> inputs() const;

 private:
  std::shared_ptr<JobContext> context_;
};

}  // namespace derrick::app
