#pragma once

// Helpers shared by the text importers (CSV, LAS): reading a file whole, strict number parsing and
// the way a field is quoted in an error message. Internal to lib/src/io.

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "derrick/input_error.h"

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

/// The bytes of the file at `path`. Throws InputError naming it when it cannot be opened or read.
inline std::string ReadWholeFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(source.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError(source + ": cannot open the file (" + std::strerror(errno) + ")");
  std::string text;
  // Reserving the file's size saves the reallocations of growing the string chunk by chunk.
  std::error_code size_error;
  const std::uintmax_t size = std::filesystem::file_size(path, size_error);
  if (!size_error) text.reserve(static_cast<size_t>(size));
  char buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get())) throw InputError(source + ": cannot read the file (" + std::strerror(errno) + ")");
  return text;
}

}  // namespace derrick::io::internal
