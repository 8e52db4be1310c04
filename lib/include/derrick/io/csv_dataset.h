#pragma once

// Delimited text (CSV) import: a header line naming the columns, then one row of numbers per line,
// read into derrick::io::Dataset with every column converted to SI.
//
// Usage:
//
//   io::CsvOptions options;
//   options.index_column = "Depth";                 // rows indexed by depth (ft in the file)
//   const io::Dataset log = io::ReadCsvDataset("well.csv", options);
//   const io::Channel& wob = log.Find("weight on bit");   // N, the file said "(k-lbs)"
//   // log.index: metres; log.index_kind == IndexKind::kDepth, inferred from the unit "ft"
//
//   // A file without an index column: rows are samples 0, 1, 2, ... every 4 s.
//   io::CsvOptions tanks;
//   tanks.sample_time = 4.0;
//   const io::Dataset d = io::ReadCsvDataset("dataBenchmark.csv", tanks);
//
// The header. Each cell is `name [unit]`, `name (unit)`, `name(unit)` or a bare `name`; the unit is
// whatever is inside the last pair of brackets that ends the cell, spaces trimmed ("Temp Out(
// degF)" is "Temp Out" in degF). Cells may be quoted ("uEst"), with "" for a quote inside. Only a
// trailing bracket is read as a unit: "Flow Out %" is a column called "Flow Out %" with no unit.
// Units go through units::LookupUnit, so "k-lbs", "KPa", "gal/min", "bbls" and "degF" all work;
// Channel::unit is the SI unit and Channel::source_unit the spelling in the file. A column without
// a unit keeps its values as written, with unit "" (unknown or unitless). A unit LookupUnit does
// not know is an InputError unless CsvOptions::skip_unknown_units keeps the column unconverted.
// Units are never guessed from a bare name: "Flow Out %" and "WOB" have no unit.
//
// Column names. A column is called by its name without the unit. Files that log a quantity twice,
// in two units ("Depth(ft)" and "Depth(m)"), would then have two columns called "Depth": the first
// keeps the bare name and the later ones are called "name [unit]" ("Depth [m]"). Two cells that
// are still equal after that are an InputError. A column whose header cell is empty and whose
// cells are all empty (the trailing delimiter some exporters write, `"Ts",`) is dropped; an empty
// header cell above a value is an InputError.
//
// The rows. Cells are numbers ("12.5", "-3e2", "+4") or one of CsvOptions::null_values, which
// become NaN (a null value that is itself a number, like -999.25, also matches "-999.250"). Lines
// that are empty or hold only spaces are skipped anywhere in the file, and so are comment lines
// with CsvOptions::comment (line ends may be LF or CRLF; a leading UTF-8 byte order mark is
// ignored). A single-column file therefore cannot use an empty line as a null: write "NaN".
// Every other line must have exactly as many cells as the header. CsvOptions::columns reads only
// some of the columns: the others may then hold anything.
//
// The index. Without CsvOptions::index_column the rows are samples (IndexKind::kSample, index 0,
// 1, 2, ...) and every column is a channel. With it, that column becomes the index and is not a
// channel; its values must be finite and strictly increasing (the reader does not sort, since a
// duplicate or backwards depth is usually a logging fault the user should see). index_kind "auto"
// reads the kind from the index column's unit: a time ("s", "min", ...) gives kTime in seconds, a
// length ("ft", "m") kDepth in metres; any other unit, or none, asks for index_kind explicitly.
// With an explicit "time" or "depth" the column's unit must measure that quantity, and a column
// without a unit is taken as already in s or m.
//
// sample_time: for a time index, the spacing of uniform rows (io::UniformStep, uniform_step.h) is found
// from the data unless CsvOptions::sample_time gives it; for sample rows it is CsvOptions::
// sample_time (0 = unknown). index_kind "time" without an index column means rows every
// sample_time seconds from 0. It must stay 0 for a depth index.
//
// The delimiter. CsvOptions::delimiter = 0 picks, among ',', ';', tab and space (in that order
// of preference), the first that splits the header and the first data line into the same number
// (> 1) of cells. With space, runs of spaces separate one cell from the next (whitespace-aligned
// files), so a space-delimited file cannot have empty cells.
//
// Errors: anything wrong throws derrick::InputError starting with "<source>:<line>: " (1-based
// line in the file), naming the column (its 1-based position and name) where there is one, and
// saying what was expected: an empty file or no data rows, a row with the wrong number of cells, a
// cell that is neither a number nor a null value (or overflows in SI, like 1e308 klb), an index
// that is null, duplicate or decreasing,
// an unknown unit (at line 1; with skip_unknown_units only on the index column), an unclosed quote,
// an option that makes no sense.
//
// The file is read into memory once; lines are split by fast-cpp-csv-parser's io::LineReader and
// its quote policy (DESIGN.md §2: no hand-written CSV reader). A line longer than 16 MiB is an
// InputError, a limit of that library.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "derrick/io/dataset.h"

namespace derrick::io {

struct CsvOptions {
  /// ',', ';', '\t' or ' '; 0 = detect (see the file comment). Any other character is an InputError.
  char delimiter = 0;
  /// For a file without a header line (the DSATS surface data): its header cells, "name [unit]"
  /// as a header line would hold them; the file's first line is then a data row. Empty: the file's
  /// first line is its header.
  std::vector<std::string> header;
  /// The column to index the rows by, as the header names it: the name without the unit, the
  /// disambiguated "name [unit]", or the whole header cell ("Depth(ft)"). "" = none: rows are
  /// samples 0, 1, 2, ...
  std::string index_column;
  /// "time", "depth", "sample" or "auto" (from the index column's unit; kSample without an index
  /// column).
  std::string index_kind = "auto";
  /// s, >= 0. See the file comment; 0 = unknown, or found from a uniform time index.
  double sample_time = 0.0;
  /// false: values stay as written and Channel::unit = Channel::source_unit (so `unit` is then not
  /// SI, and index_unit is the file's spelling); unknown units are then accepted. The index kind
  /// is still inferred from a known unit.
  bool to_si = true;
  /// With to_si: false makes a unit units::LookupUnit does not know an InputError naming the
  /// column; true keeps such a column with its values as written, unit "" and source_unit the
  /// header's spelling (Channel::unit_unknown), so that one odd column ("ROP(1 ft)") does not make
  /// the whole file unreadable for a program that never uses it. The index column's unit must
  /// always be known.
  bool skip_unknown_units = false;
  /// Cell texts (after trimming and unquoting) read as a missing sample, NaN. Empty: every cell
  /// must be a number, an empty one too.
  std::vector<std::string> null_values = {"", "NaN", "nan", "-999.25"};
  /// The columns to read, named as for index_column; empty = all. The cells of the other columns
  /// are not parsed, so a text column (a note, a date) does not stop a program that never uses it,
  /// and those columns are neither channels nor checked for units; every row must still have a
  /// cell for each header cell. The index column is read whether it is named here or not. A name
  /// the header does not have is an InputError.
  std::vector<std::string> columns;
  /// Lines whose first character other than space or tab is this one are skipped anywhere in the
  /// file, like blank lines (the '#' notes some loggers write above the header); 0 = no comment
  /// lines. Only whole lines: a comment character inside a row is a cell's text.
  char comment = 0;
  /// Unit to use for a column instead of its header's, keyed by the whole header cell or the
  /// column name (as for index_column). For headers without a unit, or with one that is not a unit,
  /// e.g. Utah FORGE's "ROP(1 ft)" (ROP averaged over 1 ft, in ft/h): {{"ROP(1 ft)", "ft/h"}}.
  /// A key that names no column is an InputError, so a typo does not go unnoticed.
  std::map<std::string, std::string> column_units;
};

/// Reads the delimited text file at `path` (see the file comment). `source` in messages and in
/// Dataset::source is `path`; Dataset::name is the file's stem. Throws InputError if the file
/// cannot be read or is not a valid table.
Dataset ReadCsvDataset(const std::filesystem::path& path, const CsvOptions& options = {});

/// The same, from text already in memory. `source` names it in messages and Dataset::source (a
/// path, "stdin", a test fixture's name); Dataset::name is its stem as a path. Never reads or
/// writes files. A NUL byte anywhere is an InputError (binary data, not text).
Dataset ParseCsvDataset(std::string_view text, const std::string& source,
                        const CsvOptions& options = {});

}  // namespace derrick::io
