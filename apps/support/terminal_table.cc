#include "support/terminal_table.h"

#include <algorithm>
#include <cstdlib>

namespace derrick::app {

size_t DisplayWidth(const std::string& text) {
  size_t n = 0;
  for (unsigned char c : text) n += (c & 0xC0) != 0x80 ? 1 : 0;  // continuation bytes are 10xxxxxx
  return n;
}

namespace {

// A cell that reads as a number (or "-", the absent number): numbers line up on the right.
bool Numeric(const std::string& cell) {
  if (cell == "-") return true;
  if (cell.empty()) return false;
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  return end && *end == '\0';
}

}  // namespace

std::string TerminalTable(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows) {
  std::vector<bool> right(headers.size(), !rows.empty());
  for (const auto& row : rows) {
    for (size_t c = 0; c < right.size(); ++c) right[c] = right[c] && c < row.size() && Numeric(row[c]);
  }
  std::vector<size_t> width(headers.size(), 0);
  for (size_t c = 0; c < headers.size(); ++c) width[c] = DisplayWidth(headers[c]);
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], DisplayWidth(row[c]));
  }
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string l;
    for (size_t c = 0; c < width.size(); ++c) {
      const std::string cell = c < cells.size() ? cells[c] : "";
      const std::string pad(width[c] - DisplayWidth(cell), ' ');
      l += "  " + (right[c] ? pad + cell : cell + (c + 1 < width.size() ? pad : ""));
    }
    while (!l.empty() && l.back() == ' ') l.pop_back();
    out += l + "\n";
  };
  line(headers);
  for (const auto& row : rows) line(row);
  return out;
}

}  // namespace derrick::app
