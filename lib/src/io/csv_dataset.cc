#include "derrick/io/csv_dataset.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

// fast-cpp-csv-parser copies file names with strncpy into fixed buffers, on purpose; GCC's
// truncation warning fires after inlining, where the system-header exemption no longer applies.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#endif
#include <csv.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include "derrick/input_error.h"
#include "derrick/io/text.h"
#include "derrick/io/uniform_step.h"
#include "derrick/units/units.h"

#include "whole_file.h"

namespace derrick::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A line of spaces only, or one whose first other character is `comment` (0: no comments).
bool IsSkipped(const char* line, char comment) {
  for (; *line != '\0'; ++line) {
    if (*line != ' ' && *line != '\t' && *line != '\r') return comment != '\0' && *line == comment;
  }
  return true;
}

std::string Where(const std::string& source, unsigned line) {
  return source + ":" + std::to_string(line) + ": ";
}

// Splits a line in place with fast-cpp-csv-parser's quote policy ("" inside quotes is a quote)
// and trim policy. The views point into `line`. With a space delimiter, runs of spaces are one
// separator, as in whitespace-aligned files. Throws io::error::escaped_string_not_closed.
template <char kSep>
void SplitCells(char* line, std::vector<std::string_view>* cells) {
  using Quote = ::io::double_quote_escape<kSep, '"'>;
  using Trimmer = ::io::trim_chars<' ', '\t'>;
  cells->clear();
  char* rest = line;
  while (rest != nullptr) {
    char* begin = rest;
    char* end = begin + (Quote::find_next_column_end(begin) - begin);
    if (*end == '\0') {
      rest = nullptr;
    } else {
      *end = '\0';
      rest = end + 1;
    }
    Trimmer::trim(begin, end);
    if (kSep == ' ' && begin == end) continue;
    Quote::unescape(begin, end);
    cells->emplace_back(begin, static_cast<size_t>(end - begin));
  }
}

using Splitter = void (*)(char*, std::vector<std::string_view>*);

Splitter SplitterFor(char delimiter) {
  switch (delimiter) {
    case ',': return &SplitCells<','>;
    case ';': return &SplitCells<';'>;
    case '\t': return &SplitCells<'\t'>;
    case ' ': return &SplitCells<' '>;
    default: return nullptr;
  }
}

// Cells of `line` with `delimiter`, or -1 when a quote is not closed; `line` is left untouched.
long CountCells(const std::string& line, char delimiter) {
  std::string copy = line;
  std::vector<std::string_view> cells;
  try {
    SplitterFor(delimiter)(copy.data(), &cells);
  } catch (const ::io::error::base&) {
    return -1;
  }
  return static_cast<long>(cells.size());
}

// The first delimiter, in order of preference, that splits both lines into the same number (> 1)
// of cells. Failing that, ',' (so that a one-column file works and a ragged one gets a cell-count
// error on its first data line).
char DetectDelimiter(const std::string& header, const std::string& first_row) {
  for (const char candidate : {',', ';', '\t', ' '}) {
    const long n = CountCells(header, candidate);
    if (n > 1 && n == CountCells(first_row, candidate)) return candidate;
  }
  return ',';
}

// Splits a header cell "name [unit]", "name (unit)" or "name(unit)" at the trailing bracket.
std::pair<std::string, std::string> SplitNameAndUnit(std::string_view cell) {
  cell = Trim(cell);
  if (cell.size() >= 2) {
    const char close = cell.back();
    const char open = close == ']' ? '[' : close == ')' ? '(' : '\0';
    if (open != '\0') {
      const size_t at = cell.rfind(open);
      if (at != std::string_view::npos && at > 0) {
        const std::string_view name = Trim(cell.substr(0, at));
        if (!name.empty()) {
          return {std::string(name), std::string(Trim(cell.substr(at + 1, cell.size() - at - 2)))};
        }
      }
    }
  }
  return {std::string(cell), std::string()};
}

struct Column {
  std::string header;       // the whole cell, trimmed and unquoted
  std::string name;         // header without the unit, disambiguated
  std::string unit_text;    // from the header or CsvOptions::column_units
  std::string unit;         // Channel::unit
  double scale = 1.0;
  double offset = 0.0;
  bool unnamed = false;     // empty header cell: every cell below must be empty too
  bool read = true;         // false: not in CsvOptions::columns, its cells are not parsed
  std::string unknown_unit_message;  // LookupUnit's, when the unit is unknown and kept unconverted
  std::vector<double> values;
};

std::string ColumnLabel(const std::vector<Column>& columns, size_t j) {
  return "column " + std::to_string(j + 1) + " '" + columns[j].name + "'";
}

// Index of the column called `key` by name first, then by whole header cell; -1 if none.
long FindColumn(const std::vector<Column>& columns, const std::string& key) {
  for (size_t j = 0; j < columns.size(); ++j) {
    if (!columns[j].unnamed && columns[j].name == key) return static_cast<long>(j);
  }
  for (size_t j = 0; j < columns.size(); ++j) {
    if (!columns[j].unnamed && columns[j].header == key) return static_cast<long>(j);
  }
  return -1;
}

std::string UnknownUnitMessage(const std::vector<Column>& columns, size_t j, const std::string& lookup_error) {
  return ColumnLabel(columns, j) + ": " + lookup_error +
         "; fix the header, or give the column's unit in the job: units = {\"" + columns[j].name + "\" = \"...\"}";
}

std::string ColumnList(const std::vector<Column>& columns) {
  std::string out;
  for (const Column& c : columns) {
    if (c.unnamed) continue;
    out += (out.empty() ? "'" : ", '") + c.name + "'";
  }
  return out;
}

std::vector<Column> ParseHeader(const std::vector<std::string_view>& cells, const std::string& where) {
  std::vector<Column> columns(cells.size());
  for (size_t j = 0; j < cells.size(); ++j) {
    Column& c = columns[j];
    c.header = std::string(Trim(cells[j]));
    auto [name, unit] = SplitNameAndUnit(c.header);
    c.unnamed = name.empty();
    c.name = std::move(name);
    c.unit_text = std::move(unit);
  }
  // Later duplicates become "name [unit]"; compare against every earlier final name, so that a
  // rename cannot collide with a column that was already called that.
  for (size_t j = 0; j < columns.size(); ++j) {
    if (columns[j].unnamed) continue;
    for (size_t k = 0; k < j; ++k) {
      if (columns[k].unnamed || columns[k].name != columns[j].name) continue;
      // The same name in the same unit: two columns that claim to be the same quantity, and which
      // one a job reads would be the file's order, not the user's choice.
      if (columns[k].unit_text == columns[j].unit_text) {
        throw InputError(where + "columns " + std::to_string(k + 1) + " and " + std::to_string(j + 1) + " are both '" +
                         columns[j].header + "' (expected unique column names, or the same name in different units)");
      }
      if (!columns[j].unit_text.empty()) {
        columns[j].name += " [" + columns[j].unit_text + "]";
      }
      for (size_t m = 0; m < j; ++m) {
        if (!columns[m].unnamed && columns[m].name == columns[j].name) {
          throw InputError(where + "columns " + std::to_string(m + 1) + " and " + std::to_string(j + 1) +
                           " are both called '" + columns[j].name +
                           "' (expected unique column names, or the same name in different units)");
        }
      }
      break;
    }
  }
  return columns;
}

// With CsvOptions::columns, marks every other column as not read; the index column is read
// whether the list names it or not.
void SelectColumns(std::vector<Column>* columns, const CsvOptions& options, const std::string& where) {
  if (options.columns.empty()) return;
  for (Column& c : *columns) c.read = false;
  for (const std::string& key : options.columns) {
    const long j = FindColumn(*columns, key);
    if (j < 0) {
      throw InputError(where + "no column '" + key + "' to read (the file's columns: " +
                       ColumnList(*columns) + ")");
    }
    (*columns)[j].read = true;
  }
  // Not found, the index is reported below with its own message.
  if (const long j = FindColumn(*columns, options.index_column); j >= 0) (*columns)[j].read = true;
}

enum class Kind { kAuto, kTime, kDepth, kSample };

Kind ParseKind(const std::string& text, const std::string& source) {
  if (text == "auto") return Kind::kAuto;
  if (text == "time") return Kind::kTime;
  if (text == "depth") return Kind::kDepth;
  if (text == "sample") return Kind::kSample;
  throw InputError(source + ": CsvOptions::index_kind is '" + text +
                   "' (expected 'time', 'depth', 'sample' or 'auto')");
}

// Sets the unit fields of every named column. An unknown unit throws naming the column, or, with
// skip_unknown_units, leaves the column unconverted (unit "", unit_unknown); the index is checked
// later, since its unit must always be known.
void ResolveUnits(std::vector<Column>* columns, const CsvOptions& options, const std::string& where) {
  for (const auto& [key, unit] : options.column_units) {
    const long j = FindColumn(*columns, key);
    if (j < 0) {
      throw InputError(where + "the units map (units = {...}) names the column '" +
                       key + "', which the header does not have (columns: " + ColumnList(*columns) + ")");
    }
    (*columns)[j].unit_text = std::string(Trim(unit));
  }
  for (size_t j = 0; j < columns->size(); ++j) {
    Column& c = (*columns)[j];
    if (c.unnamed || !c.read || c.unit_text.empty()) continue;
    if (!options.to_si) {
      c.unit = c.unit_text;
      continue;
    }
    try {
      const units::Unit& u = units::LookupUnit(c.unit_text);
      c.unit = std::string(u.si);
      c.scale = u.scale;
      c.offset = u.offset;
    } catch (const InputError& e) {
      if (options.skip_unknown_units) {
        c.unknown_unit_message = e.what();
        continue;
      }
      throw InputError(where + UnknownUnitMessage(*columns, j, e.what()));
    }
  }
}

class NullMatcher {
 public:
  explicit NullMatcher(const std::vector<std::string>& nulls) {
    for (const std::string& n : nulls) {
      texts_.push_back(n);
      const std::optional<double> v = ParseNumber(Trim(n));
      if (v && std::isfinite(*v)) numbers_.push_back(*v);
    }
  }
  bool MatchesText(std::string_view cell) const {
    for (const std::string& t : texts_) {
      if (cell == t) return true;
    }
    return false;
  }
  bool empty() const { return texts_.empty(); }
  bool MatchesNumber(double value) const {
    for (const double n : numbers_) {
      if (value == n) return true;
    }
    return false;
  }

 private:
  std::vector<std::string> texts_;
  std::vector<double> numbers_;
};

}  // namespace

Dataset ParseCsvDataset(std::string_view text, const std::string& source, const CsvOptions& options) {
  const Kind kind_option = ParseKind(options.index_kind, source);
  if (options.delimiter != 0 && SplitterFor(options.delimiter) == nullptr) {
    throw InputError(source + ": CsvOptions::delimiter is '" + std::string(1, options.delimiter) +
                     "' (expected ',', ';', tab, space, or 0 to detect)");
  }
  if (!(options.sample_time >= 0.0) || !std::isfinite(options.sample_time)) {
    throw InputError(source + ": CsvOptions::sample_time is " + FormatNumber(options.sample_time) +
                     " (expected a finite number >= 0, 0 = unknown)");
  }
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n');
    throw InputError(Where(source, line) + "a NUL byte: this is binary data, not delimited text");
  }
  if (Trim(text).empty()) {
    throw InputError(source + ": the file is empty (expected a header line naming the columns, then rows)");
  }

  // LineReader copies the text into its own buffer and hands out NUL-terminated lines, which the
  // splitter may then modify in place.
  ::io::LineReader reader(source, text.data(), text.data() + text.size());
  auto next_line = [&]() -> char* {
    try {
      char* line;
      while ((line = reader.next_line()) != nullptr && IsSkipped(line, options.comment)) {
      }
      return line;
    } catch (const ::io::error::base& e) {
      throw InputError(Where(source, reader.get_file_line()) + e.what());
    }
  };

  // Both lines are copied: the delimiter is chosen from the two, and LineReader may reuse its
  // buffer on the next call.
  std::string header_text, first_row;
  unsigned header_line = 0, line_number = 0;
  char delimiter = options.delimiter;
  if (options.header.empty()) {
    const char* header = next_line();
    if (header == nullptr) {
      throw InputError(source + ": the file is empty (expected a header line naming the columns, then rows)");
    }
    header_text = header;
    header_line = reader.get_file_line();
    const char* first = next_line();
    if (first == nullptr) {
      throw InputError(Where(source, header_line) + "no data rows after the header (expected rows of numbers)");
    }
    first_row = first;
    line_number = reader.get_file_line();
    if (delimiter == 0) delimiter = DetectDelimiter(header_text, first_row);
  } else {
    // The header the caller gives, joined with the delimiter that splits the first row into as
    // many cells; "line 0" in messages about it.
    const char* first = next_line();
    if (first == nullptr) throw InputError(source + ": the file is empty (expected rows of numbers)");
    first_row = first;
    line_number = reader.get_file_line();
    auto joined = [&](char d) {
      std::string h;
      for (size_t i = 0; i < options.header.size(); ++i) h += (i ? std::string(1, d) : std::string()) + options.header[i];
      return h;
    };
    if (delimiter == 0) {
      delimiter = ',';
      for (const char candidate : {',', ';', '\t', ' '}) {
        if (CountCells(first_row, candidate) == static_cast<long>(options.header.size())) {
          delimiter = candidate;
          break;
        }
      }
    }
    header_text = joined(delimiter);
  }
  const Splitter split = SplitterFor(delimiter);
  std::vector<std::string_view> cells;

  const std::string header_where = Where(source, header_line);
  try {
    split(header_text.data(), &cells);  // the cells point into header_text from here on
  } catch (const ::io::error::base&) {
    throw InputError(header_where + "a quoted header cell is not closed (expected a closing '\"')");
  }
  std::vector<Column> columns = ParseHeader(cells, header_where);
  SelectColumns(&columns, options, header_where);
  ResolveUnits(&columns, options, header_where);

  // The index.
  long index_column = -1;
  Kind kind = kind_option;
  double index_scale = 1.0, index_offset = 0.0;
  Dataset data;
  data.header_where = source + ":" + std::to_string(header_line);
  if (!options.index_column.empty()) {
    index_column = FindColumn(columns, options.index_column);
    if (index_column < 0) {
      throw InputError(header_where + "no column '" + options.index_column +
                       "' for the index column (index_column; columns: " + ColumnList(columns) + ")");
    }
    const Column& c = columns[index_column];
    if (!c.unknown_unit_message.empty()) {
      throw InputError(header_where + "the index " + UnknownUnitMessage(columns, index_column, c.unknown_unit_message));
    }
    const units::Unit* unit = nullptr;
    if (!c.unit_text.empty()) {
      try {
        unit = &units::LookupUnit(c.unit_text);
      } catch (const InputError&) {
        // Only reached with to_si = false; an explicit kind then has to be trusted.
      }
    }
    const std::string label = ColumnLabel(columns, index_column);
    if (kind == Kind::kAuto) {
      if (unit != nullptr && unit->si == "s") {
        kind = Kind::kTime;
      } else if (unit != nullptr && unit->si == "m") {
        kind = Kind::kDepth;
      } else {
        const std::string what =
            c.unit_text.empty() ? std::string("a column without a unit") : "its unit '" + c.unit_text + "'";
        throw InputError(header_where + "cannot tell the index kind of " + label + " from " + what +
                         " (expected a unit of time or length in its header)");
      }
    }
    if (unit != nullptr && ((kind == Kind::kTime && unit->si != "s") || (kind == Kind::kDepth && unit->si != "m"))) {
      throw InputError(header_where + label + " is in '" + c.unit_text + "', not a unit of " +
                       (kind == Kind::kTime ? "time" : "length") + " as index_kind '" + options.index_kind +
                       "' expects");
    }
    data.index_name = c.name;
    data.index_source_unit = c.unit_text;
    if (kind == Kind::kSample) {
      data.index_unit = "1";
    } else if (options.to_si || c.unit_text.empty()) {
      data.index_unit = kind == Kind::kTime ? "s" : "m";
      index_scale = c.scale;
      index_offset = c.offset;
    } else {
      data.index_unit = c.unit_text;
    }
  } else if (kind == Kind::kDepth) {
    throw InputError(source + ": index_kind 'depth' needs CsvOptions::index_column (the depth column)");
  } else if (kind == Kind::kTime) {
    if (options.sample_time <= 0.0) {
      throw InputError(source + ": index_kind 'time' without an index_column needs CsvOptions::sample_time > 0");
    }
    data.index_name = "time";
    data.index_unit = "s";
  } else {
    kind = Kind::kSample;
  }
  if (kind == Kind::kDepth && options.sample_time != 0.0) {
    throw InputError(source + ": CsvOptions::sample_time is " + FormatNumber(options.sample_time) +
                     " for a depth index (expected 0: depth rows have no sample time)");
  }

  // The rows.
  const NullMatcher nulls(options.null_values);
  const size_t first_row_length = first_row.size();
  size_t row = 0;
  double previous_index = 0.0;
  char* line = first_row.data();
  while (line != nullptr) {
    ++row;
    // Built only on error: one string per row would cost more than parsing the row.
    const auto where = [&] { return Where(source, line_number); };
    try {
      split(line, &cells);
    } catch (const ::io::error::base&) {
      throw InputError(where() + "a quoted cell is not closed (expected a closing '\"')");
    }
    if (cells.size() != columns.size()) {
      // header_line 0: the header is the job's (CsvOptions::header), not a line of the file.
      const std::string header = header_line > 0 ? "the header (line " + std::to_string(header_line) + ")"
                                                 : "the header the job gives";
      throw InputError(where() + "expected " + std::to_string(columns.size()) + " cells, as in " + header + ", found " +
                       std::to_string(cells.size()));
    }
    for (size_t j = 0; j < columns.size(); ++j) {
      Column& c = columns[j];
      if (!c.read) continue;
      const std::string_view cell = cells[j];
      if (c.unnamed) {
        if (!cell.empty()) {
          throw InputError(where() + "column " + std::to_string(j + 1) + " has no name in the header but holds " +
                           Shown(cell) + " (expected a header cell naming it)");
        }
        continue;
      }
      double value = kNaN;
      const std::optional<double> number = ParseNumber(cell);
      if (number && std::isfinite(*number)) {
        if (!nulls.MatchesNumber(*number)) value = *number;
      } else if (!nulls.MatchesText(cell)) {
        throw InputError(where() + ColumnLabel(columns, j) + ": expected a finite number" +
                         (nulls.empty() ? "" : " or a null value") + ", found " + Shown(cell));
      }
      if (static_cast<long>(j) == index_column) {
        if (std::isnan(value)) {
          throw InputError(where() + "row " + std::to_string(row) + ": the index " + ColumnLabel(columns, j) +
                           " is null (" + Shown(cell) + "; expected a number)");
        }
        if (row > 1 && !(value > previous_index)) {
          throw InputError(where() + "row " + std::to_string(row) + ": the index " + ColumnLabel(columns, j) + " (" +
                           FormatNumber(value) + ") is not greater than the previous row's (" +
                           FormatNumber(previous_index) +
                           "): a duplicate or decreasing index (expected strictly increasing values)");
        }
        previous_index = value;
      }
      const double si = static_cast<long>(j) == index_column ? value * index_scale + index_offset
                                                             : value * c.scale + c.offset;
      if (std::isinf(si)) {
        throw InputError(where() + ColumnLabel(columns, j) + ": " + Shown(cell) + " " + c.unit_text +
                         " is out of range in SI (expected a magnitude below 1e308)");
      }
      if (static_cast<long>(j) == index_column) {
        data.index.push_back(si);
      } else {
        c.values.push_back(si);
      }
    }
    if (row == 1) {
      // Reserving for the row count the first row's length suggests saves most reallocations on
      // large files. Only now: a row with all its cells is at least one byte per column long, so
      // the reservation stays within a few times the text's size however wide the header is.
      const size_t rows_hint = text.size() / (first_row_length + 1) + 1;
      for (Column& c : columns) {
        if (!c.unnamed && c.read) c.values.reserve(rows_hint);
      }
      if (index_column >= 0) data.index.reserve(rows_hint);
    }
    line = next_line();
    line_number = reader.get_file_line();
  }

  data.name = std::filesystem::path(source).stem().string();
  data.source = source;
  if (index_column < 0) {
    data.index.resize(row);
    for (size_t i = 0; i < row; ++i) {
      data.index[i] = kind == Kind::kTime ? static_cast<double>(i) * options.sample_time : static_cast<double>(i);
    }
  }
  switch (kind) {
    case Kind::kTime: {
      data.index_kind = IndexKind::kTime;
      // A time column that steps uniformly fixes the sample time; a given one that contradicts it
      // would build models at the wrong rate (0.5 s on 0.1-s data).
      const double step = index_column >= 0 ? UniformStep(data.index) : 0.0;
      if (options.sample_time > 0.0 && step > 0.0 && std::abs(options.sample_time - step) > 1e-6 * step) {
        throw InputError(source + ": sample_time = " + FormatNumber(options.sample_time) +
                         " s contradicts the step of its time column (" + FormatNumber(step) +
                         " s): leave sample_time out, or resample");
      }
      data.sample_time = options.sample_time > 0.0 ? options.sample_time : step;
      break;
    }
    case Kind::kDepth:
      data.index_kind = IndexKind::kDepth;
      break;
    default:
      data.index_kind = IndexKind::kSample;
      data.sample_time = options.sample_time;
      break;
  }
  for (size_t j = 0; j < columns.size(); ++j) {
    if (columns[j].unnamed || !columns[j].read || static_cast<long>(j) == index_column) continue;
    data.channels.push_back(Channel{std::move(columns[j].name), std::move(columns[j].unit),
                                    std::move(columns[j].unit_text), std::move(columns[j].values)});
  }
  data.Validate();
  return data;
}

Dataset ReadCsvDataset(const std::filesystem::path& path, const CsvOptions& options) {
  const std::string source = path.string();
  const std::string text = internal::ReadWholeFile(path);
  return ParseCsvDataset(text, source, options);
}

}  // namespace derrick::io
