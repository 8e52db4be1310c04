#include "derrick/io/witsml_reader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <pugixml.hpp>

#include "derrick/input_error.h"
#include "derrick/io/text.h"
#include "derrick/io/uniform_step.h"
#include "derrick/units/units.h"

namespace derrick::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// pugixml reports byte offsets; users need the line and column their editor shows.
class Locator final {
 public:
  Locator(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  std::string Where(ptrdiff_t offset) const {
    if (offset < 0) return source_;
    const size_t end = std::min(static_cast<size_t>(offset), text_.size());
    size_t line = 1;
    size_t line_start = 0;
    for (size_t i = 0; i < end; ++i) {
      if (text_[i] == '\n') {
        ++line;
        line_start = i + 1;
      }
    }
    return source_ + ":" + std::to_string(line) + ":" + std::to_string(end - line_start + 1);
  }

  [[noreturn]] void Fail(ptrdiff_t offset, const std::string& what) const {
    throw InputError(Where(offset) + ": " + what);
  }

 private:
  std::string_view text_;
  const std::string& source_;
};

// WITSML documents use a default namespace, but some exporters write "witsml:log"; pugixml does
// not resolve namespaces, so elements are matched by their local name.
std::string_view LocalName(pugi::xml_node node) {
  const std::string_view name = node.name();
  const size_t colon = name.find(':');
  return colon == std::string_view::npos ? name : name.substr(colon + 1);
}

pugi::xml_node Child(pugi::xml_node node, std::string_view local_name) {
  for (pugi::xml_node c = node.first_child(); c; c = c.next_sibling()) {
    if (c.type() == pugi::node_element && LocalName(c) == local_name) return c;
  }
  return {};
}

// The offset of an element's '<' (pugixml points at the name after it).
ptrdiff_t OffsetOf(pugi::xml_node node) {
  ptrdiff_t offset = node.offset_debug();
  if (offset > 0 && node.type() == pugi::node_element) --offset;
  return offset;
}

// The offset of the text child_value() returns, so that a position inside the text maps back to
// the file; the element itself when it has no text.
ptrdiff_t TextOffset(pugi::xml_node node) {
  for (pugi::xml_node c = node.first_child(); c; c = c.next_sibling()) {
    if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) return c.offset_debug();
  }
  return OffsetOf(node);
}

ptrdiff_t Plus(ptrdiff_t offset, size_t delta) {
  return offset < 0 ? offset : offset + static_cast<ptrdiff_t>(delta);
}

// One entry of a comma-separated list, trimmed, with where it starts inside the list's text.
struct Field {
  std::string_view text;
  size_t pos;
};

Field TrimField(std::string_view raw, size_t raw_pos) {
  const std::string_view text = Trim(raw);
  if (text.empty()) return {{}, raw_pos};
  return {text, raw_pos + static_cast<size_t>(text.data() - raw.data())};
}

std::vector<Field> SplitList(std::string_view text) {
  std::vector<Field> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const size_t end = comma == std::string_view::npos ? text.size() : comma;
    fields.push_back(TrimField(text.substr(start, end - start), start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

// UTC seconds since 1970 split into whole seconds and a fraction, so that differences between
// stamps of a long log keep sub-microsecond precision.
struct Stamp {
  int64_t seconds;
  double fraction;
};

bool ReadDigits(std::string_view s, size_t& pos, size_t count, int& out) {
  if (pos + count > s.size()) return false;
  int value = 0;
  for (size_t i = 0; i < count; ++i) {
    const char c = s[pos + i];
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
  }
  pos += count;
  out = value;
  return true;
}

bool Expect(std::string_view s, size_t& pos, char c) {
  if (pos >= s.size() || s[pos] != c) return false;
  ++pos;
  return true;
}

// xsd:dateTime as WITSML writes it: YYYY-MM-DDThh:mm:ss[.f...][Z|+hh:mm|-hh:mm|+hhmm], with
// 't' or a space accepted for 'T'. A stamp without a zone is taken as UTC.
std::optional<Stamp> ParseIsoTime(std::string_view s) {
  size_t pos = 0;
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, sec = 0;
  if (!ReadDigits(s, pos, 4, y) || !Expect(s, pos, '-') || !ReadDigits(s, pos, 2, mo) ||
      !Expect(s, pos, '-') || !ReadDigits(s, pos, 2, d)) {
    return std::nullopt;
  }
  if (pos >= s.size() || (s[pos] != 'T' && s[pos] != 't' && s[pos] != ' ')) return std::nullopt;
  ++pos;
  if (!ReadDigits(s, pos, 2, h) || !Expect(s, pos, ':') || !ReadDigits(s, pos, 2, mi) ||
      !Expect(s, pos, ':') || !ReadDigits(s, pos, 2, sec)) {
    return std::nullopt;
  }
  double fraction = 0.0;
  if (pos < s.size() && (s[pos] == '.' || s[pos] == ',')) {
    ++pos;
    const size_t first = pos;
    double scale = 0.1;
    while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') {
      fraction += (s[pos] - '0') * scale;
      scale *= 0.1;
      ++pos;
    }
    if (pos == first) return std::nullopt;
  }
  int64_t zone_seconds = 0;
  if (pos < s.size()) {
    if (s[pos] == 'Z' || s[pos] == 'z') {
      ++pos;
    } else if (s[pos] == '+' || s[pos] == '-') {
      const int sign = s[pos] == '-' ? -1 : 1;
      ++pos;
      int zh = 0, zm = 0;
      if (!ReadDigits(s, pos, 2, zh)) return std::nullopt;
      if (pos < s.size()) {
        Expect(s, pos, ':');
        if (!ReadDigits(s, pos, 2, zm)) return std::nullopt;
      }
      if (zh > 23 || zm > 59) return std::nullopt;
      zone_seconds = sign * (zh * 3600 + zm * 60);
    }
  }
  if (pos != s.size()) return std::nullopt;
  namespace chr = std::chrono;
  const chr::year_month_day date{chr::year{y}, chr::month{static_cast<unsigned>(mo)},
                                 chr::day{static_cast<unsigned>(d)}};
  if (!date.ok()) return std::nullopt;
  // 24:00:00 is the end of the day in xsd:dateTime; 60 s is a leap second.
  const bool end_of_day = h == 24 && mi == 0 && sec == 0 && fraction == 0.0;
  if ((h > 23 && !end_of_day) || mi > 59 || sec > 60) return std::nullopt;
  const int64_t days = chr::sys_days{date}.time_since_epoch().count();
  return Stamp{days * 86400 + h * 3600 + mi * 60 + sec - zone_seconds, fraction};
}

struct CurveInfo {
  pugi::xml_node node;
  pugi::xml_node unit;       // <unit>, may be empty
  pugi::xml_node null_value;  // <nullValue>, may be empty
  std::string type;          // <typeLogData>, lower case
};

bool IsNonNumericType(const std::string& type) {
  return type == "string" || type == "date time" || type == "datetime" || type == "boolean";
}

enum class Role { kIndex, kValue, kSkipped };

struct Column {
  std::string name;
  Role role = Role::kValue;
  double scale = 1.0;
  double offset = 0.0;
  bool has_null = false;
  double null_value = 0.0;
  std::string null_text;
  int channel = -1;
};

struct IndexSpec {
  IndexKind kind = IndexKind::kDepth;
  bool date_time = false;
  double scale = 1.0;
  double offset = 0.0;
  std::string si;
};

class LogParser final {
 public:
  LogParser(pugi::xml_node log, int number, const Locator& locator, const std::string& source,
            const WitsmlOptions& options, std::set<std::string>* used_units)
      : log_(log), number_(number), loc_(locator), source_(source), options_(options), used_units_(used_units) {}

  Dataset Parse() {
    ReadName();
    ReadCurveInfos();
    ReadCurveList();
    PlanIndex();
    PlanColumns();
    ReadRows();
    Finish();
    return std::move(ds_);
  }

 private:
  [[noreturn]] void Fail(ptrdiff_t offset, const std::string& what) const {
    loc_.Fail(offset, "log '" + ds_.name + "': " + what);
  }

  void ReadName() {
    std::string name;
    for (const char* tag : {"nameWell", "nameWellbore", "name"}) {
      const std::string_view part = Trim(Child(log_, tag).child_value());
      if (part.empty()) continue;
      if (!name.empty()) name += '/';
      name += part;
    }
    if (name.empty()) name = log_.attribute("uid").value();
    if (name.empty()) name = "log " + std::to_string(number_);
    ds_.name = name;
  }

  void ReadCurveInfos() {
    for (pugi::xml_node c = log_.first_child(); c; c = c.next_sibling()) {
      if (c.type() != pugi::node_element || LocalName(c) != "logCurveInfo") continue;
      const std::string mnemonic(Trim(Child(c, "mnemonic").child_value()));
      if (mnemonic.empty()) {
        Fail(OffsetOf(c), "a <logCurveInfo> has no <mnemonic>; expected the curve's name");
      }
      CurveInfo info{c, Child(c, "unit"), Child(c, "nullValue"),
                     ToLower(Trim(Child(c, "typeLogData").child_value()))};
      if (!infos_.emplace(mnemonic, info).second) {
        Fail(OffsetOf(c), "two <logCurveInfo> describe the curve " + Shown(mnemonic) +
                              "; expected one per curve");
      }
      info_order_.push_back(mnemonic);
    }
  }

  // The columns of <logData>: <mnemonicList> gives their order, which need not be that of the
  // <logCurveInfo> elements (it is not in the Volve exports).
  void ReadCurveList() {
    for (pugi::xml_node c = log_.first_child(); c; c = c.next_sibling()) {
      if (c.type() == pugi::node_element && LocalName(c) == "logData") log_data_.push_back(c);
    }
    pugi::xml_node list_node;
    std::string_view list_text;
    for (pugi::xml_node data : log_data_) {
      const pugi::xml_node node = Child(data, "mnemonicList");
      if (!node) continue;
      if (!list_node) {
        list_node = node;
        list_text = node.child_value();
      } else if (Trim(node.child_value()) != Trim(list_text)) {
        Fail(OffsetOf(node), "this <logData> has another <mnemonicList> than the first; expected "
                             "every <logData> of a log to have the same curves");
      }
    }
    if (list_node) {
      const ptrdiff_t base = TextOffset(list_node);
      for (const Field& f : SplitList(list_text)) {
        if (f.text.empty()) {
          if (Trim(list_text).empty()) {
            Fail(OffsetOf(list_node), "the curve list <mnemonicList> is empty; expected the "
                                      "comma-separated mnemonics of the data columns");
          }
          Fail(Plus(base, f.pos), "an empty mnemonic in <mnemonicList>; expected a curve name "
                                  "between each pair of commas");
        }
        names_.emplace_back(f.text);
        name_offsets_.push_back(Plus(base, f.pos));
      }
    } else {
      if (info_order_.empty()) {
        Fail(OffsetOf(log_), "the curve list is empty; expected <logData><mnemonicList> or "
                             "<logCurveInfo> elements naming the curves");
      }
      names_ = info_order_;
      for (const std::string& n : names_) name_offsets_.push_back(OffsetOf(infos_.at(n).node));
    }
    std::unordered_set<std::string> seen;
    for (size_t i = 0; i < names_.size(); ++i) {
      if (!seen.insert(names_[i]).second) {
        Fail(name_offsets_[i], "the curve " + Shown(names_[i]) +
                                   " appears twice in the curve list; expected unique mnemonics");
      }
    }
    ReadUnits();
  }

  void ReadUnits() {
    units_.assign(names_.size(), std::string());
    unit_offsets_.assign(names_.size(), OffsetOf(log_));
    pugi::xml_node unit_list;
    for (pugi::xml_node data : log_data_) {
      unit_list = Child(data, "unitList");
      if (unit_list) break;
    }
    std::vector<Field> listed;
    ptrdiff_t base = -1;
    if (unit_list) {
      listed = SplitList(unit_list.child_value());
      base = TextOffset(unit_list);
      if (listed.size() != names_.size()) {
        Fail(OffsetOf(unit_list), "<unitList> has " + std::to_string(listed.size()) +
                                      " units; expected " + std::to_string(names_.size()) +
                                      ", one per curve of <mnemonicList>");
      }
    }
    for (size_t i = 0; i < names_.size(); ++i) {
      const auto info = infos_.find(names_[i]);
      const bool has_info_unit = info != infos_.end() && info->second.unit;
      const std::string_view info_unit =
          has_info_unit ? Trim(info->second.unit.child_value()) : std::string_view();
      if (unit_list) {
        units_[i] = listed[i].text;
        unit_offsets_[i] = Plus(base, listed[i].pos);
        if (has_info_unit && info_unit != listed[i].text) {
          Fail(unit_offsets_[i], "curve " + Shown(names_[i]) + ": <unitList> gives the unit " +
                                     Shown(listed[i].text) + " but its <logCurveInfo> says " +
                                     Shown(info_unit) + "; expected the same unit in both");
        }
      } else if (has_info_unit) {
        units_[i] = info_unit;
        unit_offsets_[i] = TextOffset(info->second.unit);
      } else if (info != infos_.end()) {
        unit_offsets_[i] = OffsetOf(info->second.node);
      }
      // The units map replaces the file's unit (after the consistency check above, which is about
      // the file itself); messages still point at where the file gives the unit.
      if (const auto given = options_.units.find(names_[i]); given != options_.units.end()) {
        units_[i] = given->second;
        used_units_->insert(given->first);
      }
    }
  }

  void PlanIndex() {
    const pugi::xml_node index_curve = Child(log_, "indexCurve");
    const std::string_view wanted = Trim(index_curve.child_value());
    if (wanted.empty()) {
      index_column_ = 0;  // WITSML puts the index first; an export without <indexCurve> relies on it
    } else {
      const auto it = std::find(names_.begin(), names_.end(), wanted);
      if (it == names_.end()) {
        Fail(OffsetOf(index_curve), "the index curve " + Shown(wanted) +
                                        " is not in the curve list; expected one of the "
                                        "mnemonics of <mnemonicList>");
      }
      index_column_ = static_cast<size_t>(it - names_.begin());
    }
    const std::string& name = names_[index_column_];
    const auto info = infos_.find(name);
    const std::string curve_type = info == infos_.end() ? std::string() : info->second.type;
    const pugi::xml_node type_node = Child(log_, "indexType");
    const std::string type = ToLower(Trim(type_node.child_value()));

    std::string expected_si;
    if (type == "date time" || (type.empty() && curve_type == "date time")) {
      index_.kind = IndexKind::kTime;
      index_.date_time = true;
      index_.si = "s";
      return;
    }
    if (type == "elapsed time") {
      expected_si = "s";
    } else if (type == "measured depth" || type == "vertical depth" || type == "length") {
      expected_si = "m";
    } else if (!type.empty()) {
      Fail(OffsetOf(type_node), "indexType " + Shown(type) +
                                    " is not supported; expected measured depth, vertical depth, "
                                    "length, date time or elapsed time");
    }
    const units::Unit* unit = nullptr;
    try {
      unit = &units::LookupUnit(units_[index_column_]);
    } catch (const InputError&) {
      Fail(unit_offsets_[index_column_], "the index curve " + Shown(name) + " has the unit " +
                                             Shown(units_[index_column_]) +
                                             ", which derrick does not know; expected a unit of "
                                             "length (m, ft) or time (s, ms), or the curve's unit in "
                                             "the units map (WitsmlOptions::units; a job's units = "
                                             "{" + name + " = \"...\"})");
    }
    if (expected_si.empty()) {  // no <indexType>: the unit says what the index measures
      if (unit->si != "m" && unit->si != "s") {
        Fail(unit_offsets_[index_column_], "without <indexType>, the index curve " + Shown(name) +
                                               " with unit " + Shown(units_[index_column_]) +
                                               " is neither a depth nor a time; expected a unit "
                                               "of length (m, ft) or time (s)");
      }
      expected_si = unit->si;
    }
    if (unit->si != expected_si) {
      Fail(unit_offsets_[index_column_],
           "the index curve " + Shown(name) + " has the unit " + Shown(units_[index_column_]) +
               "; expected a unit of " + (expected_si == "m" ? "length (m, ft)" : "time (s, ms)") +
               " for indexType " + Shown(type));
    }
    index_.kind = expected_si == "m" ? IndexKind::kDepth : IndexKind::kTime;
    index_.scale = unit->scale;
    index_.offset = unit->offset;
    index_.si = expected_si;
  }

  void PlanColumns() {
    const pugi::xml_node log_null = Child(log_, "nullValue");
    columns_.resize(names_.size());
    for (size_t i = 0; i < names_.size(); ++i) {
      Column& col = columns_[i];
      col.name = names_[i];
      if (i == index_column_) {
        col.role = Role::kIndex;
        continue;
      }
      const auto info = infos_.find(col.name);
      if (info != infos_.end() && IsNonNumericType(info->second.type)) {
        col.role = Role::kSkipped;
        skipped_.push_back(col.name);
        continue;
      }
      Channel channel{col.name, "", units_[i], {}};
      try {
        const units::Unit& unit = units::LookupUnit(units_[i]);
        col.scale = unit.scale;
        col.offset = unit.offset;
        channel.unit = unit.si;
      } catch (const InputError&) {
        if (!options_.skip_unknown_units) {
          Fail(unit_offsets_[i], "curve " + Shown(col.name) + " has the unit " + Shown(units_[i]) +
                                     ", which derrick does not know (derrick/units/units.h); "
                                     "expected a known unit, or the curve's unit in the units "
                                     "map (WitsmlOptions::units; a job's units = {" + col.name +
                                     " = \"...\"}), or WitsmlOptions::skip_unknown_units to "
                                     "keep it unconverted");
        }
      }
      const pugi::xml_node null_node =
          (info != infos_.end() && info->second.null_value) ? info->second.null_value : log_null;
      const std::string_view null_text = Trim(null_node.child_value());
      if (!null_text.empty()) {
        const std::optional<double> null_value = ParseNumber(null_text);
        if (!null_value) {
          Fail(TextOffset(null_node), "the null value " + Shown(null_text) + " of curve " +
                                          Shown(col.name) + " is not a number; expected e.g. "
                                                            "-999.25");
        }
        col.null_value = *null_value;
        col.has_null = true;
        col.null_text = null_text;
      }
      col.channel = static_cast<int>(ds_.channels.size());
      ds_.channels.push_back(std::move(channel));
    }
  }

  void ReadRows() {
    size_t rows = 0;
    for (pugi::xml_node data : log_data_) {
      for (pugi::xml_node row = data.first_child(); row; row = row.next_sibling()) {
        if (row.type() == pugi::node_element && LocalName(row) == "data") ++rows;
      }
    }
    ds_.index.reserve(rows);
    for (Channel& c : ds_.channels) c.values.reserve(rows);

    const bool decreasing = ToLower(Trim(Child(log_, "direction").child_value())) == "decreasing";
    size_t row_number = 0;
    std::string_view first_index_text;
    std::string_view previous_index_text;
    Stamp first_stamp{0, 0.0};
    for (pugi::xml_node data : log_data_) {
      for (pugi::xml_node row = data.first_child(); row; row = row.next_sibling()) {
        if (row.type() != pugi::node_element || LocalName(row) != "data") continue;
        ++row_number;
        const std::string_view text = row.child_value();
        const ptrdiff_t base = TextOffset(row);
        const std::string row_name = "row " + std::to_string(row_number);
        const size_t fields = static_cast<size_t>(std::count(text.begin(), text.end(), ',')) + 1;
        if (fields != columns_.size()) {
          Fail(base, row_name + " has " + std::to_string(fields) + " fields; expected " +
                         std::to_string(columns_.size()) +
                         ", one per curve of the curve list (an empty field is a null value)");
        }
        size_t start = 0;
        for (const Column& col : columns_) {
          size_t end = text.find(',', start);
          if (end == std::string_view::npos) end = text.size();
          const Field field = TrimField(text.substr(start, end - start), start);
          start = end + 1;
          const ptrdiff_t at = Plus(base, field.pos);
          if (col.role == Role::kSkipped) continue;
          if (col.role == Role::kIndex) {
            double value = 0.0;
            if (field.text.empty()) {
              Fail(at, row_name + ": the index " + Shown(col.name) +
                           " is empty; expected a value in every row");
            }
            if (index_.date_time) {
              const std::optional<Stamp> stamp = ParseIsoTime(field.text);
              if (!stamp) {
                Fail(at, row_name + ": " + Shown(field.text) + " in the index " + Shown(col.name) +
                             " is not an ISO 8601 date-time; expected e.g. "
                             "2016-01-03T10:00:00.000Z or 2016-01-03T11:00:00+01:00");
              }
              if (row_number == 1) first_stamp = *stamp;
              value = static_cast<double>(stamp->seconds - first_stamp.seconds) +
                      (stamp->fraction - first_stamp.fraction);
            } else {
              const std::optional<double> number = ParseNumber(field.text);
              if (!number || !std::isfinite(*number)) {
                Fail(at, row_name + ": " + Shown(field.text) + " in the index " + Shown(col.name) +
                             " is not a finite number; expected a number in every row");
              }
              value = *number;
              if (col.has_null && value == col.null_value) {
                Fail(at, row_name + ": the index " + Shown(col.name) + " is the null value " +
                             Shown(col.null_text) + "; expected a value in every row");
              }
              value = value * index_.scale + index_.offset;
              if (!std::isfinite(value)) {
                Fail(at, row_name + ": the index " + Shown(col.name) + " = " + Shown(field.text) +
                             " overflows when converted to SI; expected a finite depth or time");
              }
            }
            if (!ds_.index.empty()) {
              const double prev = ds_.index.back();
              if (decreasing ? !(value < prev) : !(value > prev)) {
                Fail(at, row_name + ": the index " + Shown(col.name) + " = " + Shown(field.text) +
                             (decreasing ? " does not decrease" : " does not increase") +
                             " from the previous row's " + Shown(previous_index_text) +
                             (decreasing ? "; expected a strictly decreasing index, as the log "
                                           "declares <direction>decreasing</direction>"
                                         : "; expected a strictly increasing index without "
                                           "duplicates (a log recorded upwards declares "
                                           "<direction>decreasing</direction>)"));
              }
            }
            if (row_number == 1) first_index_text = field.text;
            previous_index_text = field.text;
            ds_.index.push_back(value);
            continue;
          }
          double value = kNaN;
          if (!field.text.empty()) {
            const std::optional<double> number = ParseNumber(field.text);
            if (!number || std::isinf(*number)) {
              Fail(at, row_name + ": " + Shown(field.text) + " in curve " + Shown(col.name) +
                           " is not a finite number; expected a number" +
                           (col.has_null ? ", an empty field or the null value " + col.null_text
                                         : std::string(" or an empty field")));
            }
            value = *number;
            if ((col.has_null && value == col.null_value) || std::isnan(value)) {
              value = kNaN;
            } else {
              value = value * col.scale + col.offset;
              if (std::isinf(value)) {
                Fail(at, row_name + ": " + Shown(field.text) + " in curve " + Shown(col.name) +
                             " overflows when converted to SI; expected a value of a physical "
                             "magnitude");
              }
            }
          }
          ds_.channels[col.channel].values.push_back(value);
        }
      }
    }
    if (decreasing) {
      std::reverse(ds_.index.begin(), ds_.index.end());
      for (Channel& c : ds_.channels) std::reverse(c.values.begin(), c.values.end());
    }
    if (index_.date_time && row_number > 0) {
      // t = 0 is the earliest row, which is the last one in a log recorded backwards.
      first_time_ = decreasing ? previous_index_text : first_index_text;
      const double t0 = ds_.index.front();
      for (double& t : ds_.index) t -= t0;
    }
  }

  void Finish() {
    ds_.index_kind = index_.kind;
    ds_.index_name = names_[index_column_];
    ds_.index_unit = index_.si;
    // A date-time index is written as stamps, so it has no unit of its own to keep.
    ds_.index_source_unit = index_.date_time ? std::string() : units_[index_column_];
    if (index_.kind == IndexKind::kTime) ds_.sample_time = UniformStep(ds_.index);
    ds_.source = source_ + ":" + ds_.name;
    std::string notes;
    if (!first_time_.empty()) notes = "t = 0 at " + first_time_;
    if (!skipped_.empty()) {
      if (!notes.empty()) notes += "; ";
      notes += "skipped non-numeric curves:";
      for (size_t i = 0; i < skipped_.size(); ++i) notes += (i ? ", " : " ") + skipped_[i];
    }
    if (!notes.empty()) ds_.source += " (" + notes + ")";
    ds_.Validate();
  }

  pugi::xml_node log_;
  int number_;
  const Locator& loc_;
  const std::string& source_;
  const WitsmlOptions& options_;
  std::set<std::string>* used_units_;  // keys of options_.units that named a curve, over all logs

  Dataset ds_;
  std::unordered_map<std::string, CurveInfo> infos_;
  std::vector<std::string> info_order_;
  std::vector<pugi::xml_node> log_data_;
  std::vector<std::string> names_;  // the columns of <logData>, in order
  std::vector<ptrdiff_t> name_offsets_;
  std::vector<std::string> units_;  // as written, one per column
  std::vector<ptrdiff_t> unit_offsets_;
  size_t index_column_ = 0;
  IndexSpec index_;
  std::vector<Column> columns_;
  std::vector<std::string> skipped_;
  std::string first_time_;
};

}  // namespace

std::vector<Dataset> ParseWitsmlLogs(std::string_view xml, const std::string& source,
                                     const WitsmlOptions& options) {
  const Locator loc(xml, source);
  pugi::xml_document doc;
  // encoding_utf8 rather than auto-detection: a converted buffer would shift every offset, and
  // WITSML is UTF-8.
  const pugi::xml_parse_result parsed =
      doc.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    std::string what;
    if (parsed.status == pugi::status_no_document_element) {
      what = "no XML element found";
    } else {
      what = std::string("not well-formed XML (") + parsed.description() + ")";
      if (parsed.offset + 1 >= static_cast<ptrdiff_t>(xml.size())) {
        what += ": the document ends before its elements are closed (truncated file?)";
      }
    }
    loc.Fail(parsed.offset, what + "; expected a WITSML 1.4.1 <logs> document");
  }
  const pugi::xml_node root = doc.document_element();
  std::vector<pugi::xml_node> logs;
  if (LocalName(root) == "log") {
    logs.push_back(root);  // a bare <log>, as some tools save a single log
  } else if (LocalName(root) == "logs") {
    for (pugi::xml_node c = root.first_child(); c; c = c.next_sibling()) {
      if (c.type() == pugi::node_element && LocalName(c) == "log") logs.push_back(c);
    }
    if (logs.empty()) {
      loc.Fail(OffsetOf(root), "<logs> contains no <log>; expected at least one WITSML log");
    }
  } else {
    loc.Fail(OffsetOf(root), "the root element is " + Shown(root.name()) +
                                 "; expected <logs>, a WITSML 1.4.1 log export");
  }
  std::vector<Dataset> out;
  out.reserve(logs.size());
  std::set<std::string> used_units;
  for (size_t i = 0; i < logs.size(); ++i) {
    out.push_back(LogParser(logs[i], static_cast<int>(i + 1), loc, source, options, &used_units).Parse());
  }
  for (const auto& [key, unit] : options.units) {
    if (!used_units.count(key)) {
      throw InputError(source + ": the units map (WitsmlOptions::units; a job's units = {...}) names the curve '" +
                       key + "', which no log of the document has");
    }
  }
  return out;
}

std::vector<Dataset> ReadWitsmlLogs(const std::filesystem::path& path,
                                    const WitsmlOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path.string() + ": no such file; expected a WITSML 1.4.1 XML log export");
  }
  const uintmax_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  std::string text(ec ? 0 : static_cast<size_t>(size), '\0');
  if (ec || !in || !in.read(text.data(), static_cast<std::streamsize>(text.size()))) {
    throw InputError(path.string() + ": cannot read the file; expected a readable WITSML file");
  }
  return ParseWitsmlLogs(text, path.string(), options);
}

}  // namespace derrick::io
