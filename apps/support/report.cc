#include "support/report.h"

#include <filesystem>
#include <stdexcept>

namespace derrick::app {
namespace {

std::string OneLine(std::string_view text) {
  std::string line;
  for (char c : text) line += (c == '\n' || c == '\r') ? ' ' : c;
  return line;
}

// A '|' would end the cell early and a line break would end the table, so both are neutralised.
std::string TableCell(std::string_view text) {
  std::string cell;
  for (char c : text) {
    if (c == '|') {
      cell += "\\|";
    } else if (c == '\n') {
      cell += "<br>";
    } else if (c != '\r') {
      cell += c;
    }
  }
  return cell;
}

std::string TableRow(const std::vector<std::string>& cells) {
  std::string row = "|";
  for (const std::string& cell : cells) {
    row += ' ';
    row += TableCell(cell);
    row += " |";
  }
  return row + "\n";
}

std::string EscapeBrackets(std::string_view text) {
  std::string escaped;
  for (char c : OneLine(text)) {
    if (c == '[' || c == ']' || c == '\\' || c == '*') escaped += '\\';
    escaped += c;
  }
  return escaped;
}

std::string LinkTarget(std::string_view path) {
  std::string target;
  for (char c : path) {
    switch (c) {
      case ' ': target += "%20"; break;
      case '(': target += "%28"; break;
      case ')': target += "%29"; break;
      case '<': target += "%3C"; break;
      case '>': target += "%3E"; break;
      default: target += c;
    }
  }
  return target;
}

}  // namespace

void ReportBuilder::BeginBlock() {
  if (!text_.empty()) text_ += '\n';
}

ReportBuilder& ReportBuilder::Heading(int level, std::string_view text) {
  if (level < 1 || level > 6) throw std::invalid_argument("ReportBuilder::Heading: level must be 1-6");
  BeginBlock();
  text_ += std::string(static_cast<std::size_t>(level), '#') + " " + OneLine(text) + "\n";
  return *this;
}

ReportBuilder& ReportBuilder::Paragraph(std::string_view text) {
  BeginBlock();
  text_ += text;
  if (text.empty() || text.back() != '\n') text_ += '\n';
  return *this;
}

ReportBuilder& ReportBuilder::Table(const std::vector<std::string>& headers,
                                    const std::vector<std::vector<std::string>>& rows) {
  if (headers.empty()) throw std::invalid_argument("ReportBuilder::Table: no headers");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != headers.size()) {
      throw std::invalid_argument("ReportBuilder::Table: row " + std::to_string(r) + " has " +
                                  std::to_string(rows[r].size()) + " cells, expected " +
                                  std::to_string(headers.size()));
    }
  }
  BeginBlock();
  text_ += TableRow(headers);
  text_ += "|";
  for (std::size_t c = 0; c < headers.size(); ++c) text_ += " --- |";
  text_ += "\n";
  for (const auto& row : rows) text_ += TableRow(row);
  return *this;
}

ReportBuilder& ReportBuilder::Image(std::string_view alt, std::string_view relative_file) {
  if (relative_file.empty() || std::filesystem::path(relative_file).is_absolute()) {
    throw std::invalid_argument("ReportBuilder::Image: '" + std::string(relative_file) +
                                "' must be a path relative to report.md");
  }
  BeginBlock();
  text_ += "![" + EscapeBrackets(alt) + "](" + LinkTarget(relative_file) + ")\n";
  return *this;
}

ReportBuilder& ReportBuilder::Image(std::string_view alt, const PlotFiles& plot) {
  const std::string image = plot.image();
  return image.empty() ? *this : Image(alt, image);
}

ReportBuilder& ReportBuilder::KeyValue(const std::vector<std::pair<std::string, std::string>>& items) {
  if (items.empty()) return *this;
  BeginBlock();
  for (const auto& [key, value] : items) {
    text_ += "- **" + EscapeBrackets(key) + "**: " + OneLine(value) + "\n";
  }
  return *this;
}

}  // namespace derrick::app
