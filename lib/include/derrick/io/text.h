#pragma once

// The text helpers that every reader in derrick shares: the CSV, LAS and WITSML importers, the
// unit table (derrick/units/units.h) and the CSV signal (Signal::FromCsvColumn). There is one set
// so that " 12.5 ", "+4", "FT" and a long garbage field mean the same thing in every format.
//
//   io::Trim("  ft \r")                   // "ft": spaces, tabs, CR, LF, VT and FF at both ends
//   io::ToLower("DateTime")               // "datetime"
//   io::EqualsIgnoringCase("KPa", "kpa")  // true
//   io::ParseNumber("+4")                 // 4.0
//   io::ParseNumber(" 4")                 // nullopt: the whole text must be the number; Trim first
//   io::Shown(field)                      // "'field'", cut after 40 characters, for messages
//
// ASCII only, on purpose: units, mnemonics and numbers are ASCII, and <cctype> and strtod depend
// on the global locale (a program that sets a German locale would read "1,5" as 1.5 and "1.5" as
// 1). Bytes outside ASCII are passed through unchanged, never case-folded or trimmed.
//
// Misuse: the views Trim returns point into its argument; trimming a temporary std::string leaves
// a dangling view (`std::string_view t = io::Trim(std::string(...));`).

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include "derrick/number_format.h"

namespace derrick::io {

/// The white space Trim removes: what the C locale's isspace() accepts.
inline constexpr std::string_view kWhiteSpace = " \t\n\r\v\f";

/// Written as comparisons, not kWhiteSpace.find(c): the LAS reader tests every byte of its data with
/// it, and the search through the six characters made that parse 1.7 times slower (433 -> 255 MB/s).
constexpr bool IsWhiteSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/// `text` without leading and trailing white space (kWhiteSpace); empty when it is all space.
constexpr std::string_view Trim(std::string_view text) {
  const size_t first = text.find_first_not_of(kWhiteSpace);
  if (first == std::string_view::npos) return {};
  return text.substr(first, text.find_last_not_of(kWhiteSpace) - first + 1);
}

constexpr char ToLower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }
constexpr char ToUpper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

/// `text` with A-Z made lower case (ASCII only, see the file comment).
inline std::string ToLower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = ToLower(c);
  return out;
}

/// `text` with a-z made upper case: LAS mnemonics and units are compared this way.
inline std::string ToUpper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = ToUpper(c);
  return out;
}

/// a == b after ASCII lower-casing, without building either string.
constexpr bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (ToLower(a[i]) != ToLower(b[i])) return false;
  }
  return true;
}

/// The number that all of `text` spells, or nullopt: no surrounding space, no unit, no thousands
/// separator. Locale-independent and correctly rounded (std::from_chars). A leading '+', which
/// spreadsheets and some LAS and WITSML writers emit, is accepted although from_chars rejects it;
/// "+", "+-1" and "++1" are not numbers. "inf" and "nan" parse (callers that need a finite value
/// check it); a literal out of the double range (1e999, 1e-999) does not.
inline std::optional<double> ParseNumber(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  }
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

/// A number for a message, with ten significant digits: derrick's one number spelling
/// (derrick/number_format.h), locale-independent like the rest of this file.
inline std::string FormatNumber(double value) { return derrick::FormatNumber(value, 10); }

/// A field from a file, quoted for a message and cut after 40 characters, so that a corrupt or
/// fuzzed file that puts megabytes in one field does not become the message.
inline std::string Shown(std::string_view field) {
  constexpr size_t kMax = 40;
  const bool cut = field.size() > kMax;
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "'" + std::string.
  std::string out;
  out.reserve(std::min(field.size(), kMax) + 5);
  out += '\'';
  out.append(field.substr(0, kMax));
  if (cut) out += "...";
  out += '\'';
  return out;
}

}  // namespace derrick::io
