#pragma once

// Field-level helpers shared by the text importers (CSV, LAS): strict number parsing and the way a
// field is quoted in an error message. Internal to lib/src/io.

#include <charconv>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace derrick::io::internal {

/// The whole text must be one number. std::from_chars rejects a leading '+', which spreadsheets and
/// some LAS writers emit, so it is skipped here (but not "+-1" or "+").
inline std::optional<double> ParseNumber(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  }
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// A number for a message, with ten significant digits.
inline std::string FormatNumber(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.10g", value);
  return buffer;
}

/// A field quoted in a message, cut after 40 characters so that a line of garbage read as one
/// field does not become the message.
inline std::string Shown(std::string_view field) {
  constexpr size_t kMax = 40;
  if (field.size() <= kMax) return "'" + std::string(field) + "'";
  return "'" + std::string(field.substr(0, kMax)) + "...'";
}

}  // namespace derrick::io::internal
