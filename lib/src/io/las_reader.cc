#include "derrick/io/las_reader.h"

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
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/io/text.h"
#include "derrick/io/uniform_step.h"
#include "derrick/units/units.h"

#include "whole_file.h"

namespace derrick::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// One line of the file, without its line break.
struct Line {
  std::string_view text;
  size_t number = 0;  // 1-based
};

class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {
    // A UTF-8 byte order mark, as Windows editors write it, is not part of the first line.
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }
  bool Next(Line* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view t = text_.substr(pos_, end - pos_);
    if (!t.empty() && t.back() == '\r') t.remove_suffix(1);
    pos_ = end + 1;
    line->text = t;
    line->number = ++number_;
    return true;
  }
  // Whether anything but blank lines and comments follows the line last returned.
  bool OnlyBlankLeft() const {
    LineCursor copy = *this;
    Line line;
    while (copy.Next(&line)) {
      const std::string_view t = Trim(line.text);
      if (!t.empty() && t.front() != '#') return false;
    }
    return true;
  }
  size_t last_number() const { return number_; }
  // Bytes after the line last returned.
  size_t remaining() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

// `MNEM.UNIT  VALUE : DESCRIPTION`, with the 1-based byte columns of the parts for messages.
struct HeaderField {
  std::string_view mnemonic;
  std::string_view unit;
  std::string_view value;
  size_t unit_column = 0;
  size_t value_column = 0;
};

class LasParser {
 public:
  LasParser(std::string_view text, const std::string& source, const LasOptions& options)
      : cursor_(text), source_(source), options_(options) {}

  Dataset Parse() {
    Line line;
    bool any = false;
    while (cursor_.Next(&line)) {
      const std::string_view t = Trim(line.text);
      if (t.empty() || t.front() == '#') continue;
      any = true;
      if (t.front() == '~') {
        StartSection(line, t);
        if (section_ == 'A') return ParseData();
        continue;
      }
      switch (section_) {
        case 0:
          throw InputError(At(line, Column(line, t)) + "expected a section line such as '~V' before " + Shown(t) +
                           " (a LAS file starts with its ~VERSION section)");
        case 'V': VersionLine(line); break;
        case 'W': WellLine(line); break;
        case 'C': CurveLine(line); break;
        default: break;  // ~P, ~O and unknown sections are not needed.
      }
    }
    if (!any) throw InputError(source_ + ": the file is empty (expected a LAS 2.0 file: ~V, ~W, ~C, then ~A)");
    throw InputError(source_ + ":" + std::to_string(cursor_.last_number()) +
                     ": the file ends without an ~A section (expected the data rows after ~C)");
  }

 private:
  struct Curve {
    std::string mnemonic;
    std::string unit_text;
    std::string si;  // "" for a curve without a unit, or one kept unconverted (skip_unknown_units)
    double scale = 1.0;
    double offset = 0.0;
    std::vector<double> values;
  };

  std::string At(const Line& line, size_t column) const {
    return source_ + ":" + std::to_string(line.number) + ":" + std::to_string(column) + ": ";
  }
  std::string At(const Line& line) const { return source_ + ":" + std::to_string(line.number) + ": "; }
  static size_t Column(const Line& line, std::string_view part) {
    return static_cast<size_t>(part.data() - line.text.data()) + 1;
  }

  void StartSection(const Line& line, std::string_view t) {
    if (t.size() < 2 || IsWhiteSpace(t[1])) {
      throw InputError(At(line, Column(line, t)) + "'~' without a section letter (expected ~V, ~W, ~C, ~P, ~O or ~A)");
    }
    const char letter = ToUpper(t[1]);
    if (letter == 'V' || letter == 'W' || letter == 'C') {
      bool& seen = letter == 'V' ? seen_v_ : letter == 'W' ? seen_w_ : seen_c_;
      if (seen) {
        throw InputError(At(line, Column(line, t)) + "a second ~" + std::string(1, letter) +
                         " section (expected each section once)");
      }
      seen = true;
    }
    section_ = letter;
    section_line_ = line.number;
    if (letter == 'C') c_section_line_ = line.number;
  }

  HeaderField SplitHeaderLine(const Line& line) const {
    const std::string_view text = line.text;
    const size_t dot = text.find('.');
    if (dot == std::string_view::npos) {
      throw InputError(At(line, Column(line, Trim(text))) + "expected 'MNEM.UNIT VALUE : DESCRIPTION', found " +
                       Shown(Trim(text)) + " (no '.')");
    }
    HeaderField f;
    f.mnemonic = Trim(text.substr(0, dot));
    size_t unit_end = dot + 1;
    while (unit_end < text.size() && text[unit_end] != ' ' && text[unit_end] != '\t') ++unit_end;
    f.unit = text.substr(dot + 1, unit_end - dot - 1);
    f.unit_column = dot + 2;
    std::string_view rest = text.substr(unit_end);
    const size_t colon = rest.rfind(':');
    if (colon != std::string_view::npos) rest = rest.substr(0, colon);
    f.value = Trim(rest);
    f.value_column = f.value.empty() ? unit_end + 1 : Column(line, f.value);
    if (f.mnemonic.empty()) {
      throw InputError(At(line, 1) + "a header line without a mnemonic before the '.' (expected 'MNEM.UNIT VALUE : "
                                     "DESCRIPTION')");
    }
    return f;
  }

  void VersionLine(const Line& line) {
    const HeaderField f = SplitHeaderLine(line);
    const std::string mnemonic = ToUpper(f.mnemonic);
    if (mnemonic == "VERS") {
      const std::optional<double> v = ParseNumber(f.value);
      if (!v || *v != 2.0) {
        throw InputError(At(line, f.value_column) + "LAS version " + Shown(f.value) +
                         " is not supported (expected VERS. 2.0)");
      }
      version_line_ = line.number;
    } else if (mnemonic == "WRAP") {
      const std::string value = ToUpper(f.value);
      if (value == "YES") {
        throw InputError(At(line, f.value_column) +
                         "wrapped LAS files are not supported (expected WRAP. NO: one row per line)");
      }
      if (value != "NO") throw InputError(At(line, f.value_column) + "WRAP is " + Shown(f.value) + " (expected NO)");
      wrap_line_ = line.number;
    }
  }

  void WellLine(const Line& line) {
    const HeaderField f = SplitHeaderLine(line);
    const std::string mnemonic = ToUpper(f.mnemonic);
    if (mnemonic == "NULL") {
      const std::optional<double> v = ParseNumber(f.value);
      if (!v || !std::isfinite(*v)) {
        throw InputError(At(line, f.value_column) + "NULL is " + Shown(f.value) +
                         " (expected a number, e.g. -999.25)");
      }
      null_ = *v;
    } else if (mnemonic == "WELL") {
      well_ = std::string(f.value);
    }
  }

  void CurveLine(const Line& line) {
    const HeaderField f = SplitHeaderLine(line);
    Curve curve;
    curve.mnemonic = std::string(f.mnemonic);
    curve.unit_text = std::string(f.unit);
    for (const Curve& other : curves_) {
      if (other.mnemonic == curve.mnemonic) {
        throw InputError(At(line, 1) + "a second curve '" + curve.mnemonic +
                         "' (expected unique mnemonics in ~C)");
      }
    }
    const bool is_index = curves_.empty();
    if (const auto given = options_.units.find(curve.mnemonic); given != options_.units.end()) {
      curve.unit_text = given->second;  // the units map replaces what ~C says
      used_units_.insert(given->first);
    }
    if (!curve.unit_text.empty()) {
      std::string unit = curve.unit_text;
      // LAS writes feet as "F"; only on the index is that unambiguous (a TEMP.F curve is degF).
      if (is_index && (ToUpper(unit) == "F" || ToUpper(unit) == "FEET")) unit = "ft";
      try {
        const units::Unit& u = units::LookupUnit(unit);
        curve.si = std::string(u.si);
        curve.scale = u.scale;
        curve.offset = u.offset;
      } catch (const InputError& e) {
        if (is_index || !options_.skip_unknown_units) {
          throw InputError(At(line, f.unit_column) + "curve '" + curve.mnemonic + "': " + e.what() +
                           "; fix ~C, or give the curve's unit in the units map (LasOptions::units; a job's "
                           "units = {" + curve.mnemonic + " = \"...\"})");
        }
      }
    }
    if (is_index) {
      const std::string m = ToUpper(curve.mnemonic);
      const bool named_depth = m == "DEPT" || m == "DEPTH";
      const bool named_time = m == "TIME" || m == "ETIM";
      const bool length = curve.si == "m", time = curve.si == "s";
      if ((named_depth && !length) || (named_time && !time) || (!length && !time)) {
        throw InputError(At(line, f.unit_column) + "the first curve '" + curve.mnemonic + "' is the index, in " +
                         (curve.unit_text.empty() ? std::string("no unit") : Shown(curve.unit_text)) +
                         " (expected DEPT or DEPTH in a unit of length such as M or FT, or TIME or ETIM in a unit "
                         "of time such as S)");
      }
      index_kind_ = length ? IndexKind::kDepth : IndexKind::kTime;
    }
    curves_.push_back(std::move(curve));
  }

  void CheckHeaderComplete(const Line& a_line) const {
    for (const auto& [key, unit] : options_.units) {
      if (!used_units_.count(key)) {
        throw InputError(At(a_line) + "the units map (LasOptions::units; a job's units = {...}) names the curve '" +
                         key + "', which ~C does not list (curves: " + CurveNames(0) + ")");
      }
    }
    if (!seen_v_) {
      throw InputError(At(a_line) + "~A before any ~V section (expected ~V with VERS. 2.0 and WRAP. NO first)");
    }
    if (version_line_ == 0) {
      throw InputError(At(a_line) + "the ~V section has no VERS line (expected VERS. 2.0)");
    }
    if (wrap_line_ == 0) {
      throw InputError(At(a_line) + "the ~V section has no WRAP line (expected WRAP. NO)");
    }
    if (!seen_c_) {
      throw InputError(At(a_line) + "~A before any ~C section (expected ~C listing the curves, index first)");
    }
    if (curves_.empty()) {
      throw InputError(At(a_line) + "the ~C section (line " + std::to_string(c_section_line_) +
                       ") lists no curves (expected the index curve first, then the others)");
    }
  }

  std::string CurveNames(size_t from) const {
    std::string out;
    for (size_t k = from; k < curves_.size(); ++k) out += (out.empty() ? "'" : ", '") + curves_[k].mnemonic + "'";
    return out;
  }

  Dataset ParseData() {
    Line a_line;
    a_line.number = section_line_;
    CheckHeaderComplete(a_line);
    const size_t n = curves_.size();
    size_t rows = 0;
    bool reserved = false;
    int direction = 0;  // +1 increasing, -1 decreasing, once two rows are read
    double previous = 0.0;
    Line line;
    while (cursor_.Next(&line)) {
      const std::string_view t = Trim(line.text);
      if (t.empty() || t.front() == '#') continue;
      if (t.front() == '~') {
        throw InputError(At(line, Column(line, t)) + "a section after ~A (expected ~A to be the last section)");
      }
      const char* p = line.text.data();
      const char* const end = p + line.text.size();
      size_t k = 0;
      while (true) {
        while (p != end && IsWhiteSpace(*p)) ++p;
        if (p == end) break;
        const char* begin = p;
        while (p != end && !IsWhiteSpace(*p)) ++p;
        const std::string_view token(begin, static_cast<size_t>(p - begin));
        const size_t column = static_cast<size_t>(begin - line.text.data()) + 1;
        if (k == n) {
          throw InputError(At(line, column) + "more than " + std::to_string(n) +
                           " values (expected one per curve of ~C: " + CurveNames(0) + ")");
        }
        Curve& curve = curves_[k];
        const std::optional<double> v = ParseNumber(token);
        if (!v || !std::isfinite(*v)) {
          throw InputError(At(line, column) + "curve '" + curve.mnemonic + "': expected a finite number, found " +
                           Shown(token));
        }
        const bool is_null = null_ && *v == *null_;
        if (k == 0) {
          if (is_null) {
            throw InputError(At(line, column) + "the index '" + curve.mnemonic + "' is NULL (" + Shown(token) +
                             "; expected a number on every row)");
          }
          if (rows > 0) {
            const int d = *v > previous ? 1 : *v < previous ? -1 : 0;
            if (d == 0) {
              throw InputError(At(line, column) + "a duplicate index: '" + curve.mnemonic + "' is " +
                               FormatNumber(*v) + " on two rows (expected strictly monotonic values)");
            }
            if (direction != 0 && d != direction) {
              throw InputError(At(line, column) + "the index '" + curve.mnemonic + "' " +
                               (direction > 0 ? "decreases" : "increases") + " to " + FormatNumber(*v) + " after " +
                               FormatNumber(previous) + " (expected it to " +
                               (direction > 0 ? "increase" : "decrease") + " on every row)");
            }
            direction = d;
          }
          previous = *v;
        }
        const double si = is_null ? kNaN : *v * curve.scale + curve.offset;
        if (std::isinf(si)) {
          throw InputError(At(line, column) + "curve '" + curve.mnemonic + "': " + Shown(token) + " " +
                           curve.unit_text + " is out of range in SI (expected a magnitude below 1e308)");
        }
        curve.values.push_back(si);
        ++k;
      }
      if (k < n) {
        const std::string missing = CurveNames(k);
        if (cursor_.OnlyBlankLeft()) {
          throw InputError(At(line, line.text.size() + 1) + "truncated file: the last line has " +
                           std::to_string(k) + " of " + std::to_string(n) + " values (no data for " + missing + ")");
        }
        throw InputError(At(line, line.text.size() + 1) + "expected " + std::to_string(n) +
                         " values (one per curve of ~C), found " + std::to_string(k) + " (no data for " + missing +
                         ")");
      }
      ++rows;
      if (!reserved) {
        // The first row's length suggests the row count; reserving saves most reallocations. Only
        // once the row is complete: it then has two bytes per curve, so the reservation stays
        // within a few times the text's size however many curves ~C lists.
        const size_t hint = cursor_.remaining() / (line.text.size() + 1) + 2;
        for (Curve& c : curves_) c.values.reserve(hint);
        reserved = true;
      }
    }
    if (rows == 0) {
      throw InputError(At(a_line) + "the ~A section has no data rows, so no curve has data (expected one row per "
                                    "line with " + std::to_string(n) + " values: " + CurveNames(0) + ")");
    }
    return MakeDataset(direction < 0);
  }

  Dataset MakeDataset(bool reverse) {
    Dataset data;
    data.source = source_;
    data.name = well_.empty() ? std::filesystem::path(source_).stem().string() : well_;
    data.index_kind = index_kind_;
    data.index_name = curves_[0].mnemonic;
    data.index_unit = index_kind_ == IndexKind::kDepth ? "m" : "s";
    data.index_source_unit = curves_[0].unit_text;
    if (reverse) {
      for (Curve& c : curves_) std::reverse(c.values.begin(), c.values.end());
    }
    data.index = std::move(curves_[0].values);
    for (size_t k = 1; k < curves_.size(); ++k) {
      Curve& c = curves_[k];
      data.channels.push_back(Channel{std::move(c.mnemonic), std::move(c.si), std::move(c.unit_text),
                                      std::move(c.values)});
    }
    if (index_kind_ == IndexKind::kTime) data.sample_time = UniformStep(data.index);
    data.Validate();
    return data;
  }

  LineCursor cursor_;
  const std::string& source_;
  const LasOptions& options_;
  std::set<std::string> used_units_;  // keys of options_.units that named a curve
  char section_ = 0;
  size_t section_line_ = 0;
  size_t c_section_line_ = 0;
  bool seen_v_ = false, seen_w_ = false, seen_c_ = false;
  size_t version_line_ = 0, wrap_line_ = 0;
  std::optional<double> null_;
  std::string well_;
  std::vector<Curve> curves_;
  IndexKind index_kind_ = IndexKind::kDepth;
};

}  // namespace

Dataset ParseLas(std::string_view text, const std::string& source, const LasOptions& options) {
  return LasParser(text, source, options).Parse();
}

Dataset ReadLas(const std::filesystem::path& path, const LasOptions& options) {
  const std::string source = path.string();
  const std::string text = internal::ReadWholeFile(path);
  return ParseLas(text, source, options);
}

}  // namespace derrick::io
