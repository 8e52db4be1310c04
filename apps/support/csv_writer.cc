#include "support/csv_writer.h"

#include <atomic>

#include <ostream>
#include <stdexcept>

#include "support/number_format.h"
#include "support/output_directory.h"

namespace derrick::app {
namespace {

void Validate(const std::vector<Column>& columns) {
  if (columns.empty()) throw std::invalid_argument("WriteCsv: no columns");
  const std::size_t rows = columns.front().values.size();
  for (const Column& column : columns) {
    if (column.name.empty()) throw std::invalid_argument("WriteCsv: a column has an empty name");
    if (column.values.size() != rows) {
      throw std::invalid_argument("WriteCsv: column '" + column.name + "' has " +
                                  std::to_string(column.values.size()) + " values, column '" +
                                  columns.front().name + "' has " + std::to_string(rows));
    }
  }
}

std::atomic<int> g_digits{10};

}  // namespace

ScopedCsvDigits::ScopedCsvDigits(int significant_digits) : previous_(g_digits.exchange(significant_digits)) {}
ScopedCsvDigits::~ScopedCsvDigits() { g_digits = previous_; }

std::string CsvHeaderCell(const Column& column) {
  std::string cell = column.name;
  if (!column.unit.empty()) cell += " [" + column.unit + "]";
  if (cell.find_first_of(",\"\r\n") == std::string::npos) return cell;
  std::string quoted = "\"";
  for (char c : cell) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

void WriteCsv(std::ostream& out, const std::vector<Column>& columns) {
  Validate(columns);
  std::string line;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c > 0) line += ',';
    line += CsvHeaderCell(columns[c]);
  }
  line += '\n';
  out << line;
  const std::size_t rows = columns.front().values.size();
  // Rows are formatted into one reused buffer and written in blocks: a 10^6-row log is written in
  // a fraction of a second instead of paying an ostream call per number.
  std::string block;
  block.reserve(1 << 16);
  const int digits = g_digits.load();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c > 0) block += ',';
      AppendNumber(block, columns[c].values[r], digits);
    }
    block += '\n';
    if (block.size() >= (1 << 16)) {
      out.write(block.data(), static_cast<std::streamsize>(block.size()));
      block.clear();
    }
  }
  out.write(block.data(), static_cast<std::streamsize>(block.size()));
}

void WriteCsv(const std::filesystem::path& path, const std::vector<Column>& columns) {
  Validate(columns);  // Before creating the temporary file, so a bad call leaves nothing behind.
  WriteFileAtomically(path, [&columns](std::ostream& out) { WriteCsv(out, columns); });
}

}  // namespace derrick::app
