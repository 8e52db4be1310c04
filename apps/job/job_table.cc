#include "job/job_table.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#define TOML_HEADER_ONLY 0
#include <toml++/toml.h>

#include "derrick/input_error.h"
#include "derrick/text_excerpt.h"
#include "derrick/units/units.h"

namespace derrick::app {

struct JobContext {
  std::filesystem::path file;
  std::string text;
  toml::table root;
  std::map<const toml::table*, std::set<std::string, std::less<>>> used;
  std::vector<NamedInput> inputs;
  std::vector<std::string> overrides;
  std::vector<OverrideOrigin> override_origins;  // one per override
};

namespace {

const toml::table* AsTable(const void* p) { return static_cast<const toml::table*>(p); }
const toml::node* AsNode(const void* p) { return static_cast<const toml::node*>(p); }

// The prefixes of the source path of a value set by JobFile::Override: on the command line, or by
// a [sweep] case (a value of the job file, but not at a line of it).
constexpr std::string_view kOverrideSource = "--set ", kSweepSource = "[sweep] case: ";

bool SourceStarts(const toml::source_region& r, std::string_view prefix) {
  return r.path && std::string_view(*r.path).substr(0, prefix.size()) == prefix;
}
bool FromOverride(const toml::source_region& r) { return SourceStarts(r, kOverrideSource); }

std::string Location(const JobContext& c, const toml::source_region& r) {
  if (FromOverride(r) || SourceStarts(r, kSweepSource)) return "(" + Excerpt(*r.path) + ")";
  std::ostringstream os;
  os << c.file.string() << ":" << r.begin.line << ":" << r.begin.column;
  return os.str();
}

std::string Dotted(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  if (key.empty()) return path;
  return path + "." + std::string(key);
}

std::string TypeName(const toml::node& n);

// "an array", "a table", ...: a type as a message says it.
std::string AType(const toml::node& n) {
  const std::string name = TypeName(n);
  return (name == "array" ? "an " : "a ") + name;
}

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer:
    case toml::node_type::floating_point: return "number";
    case toml::node_type::boolean: return "bool";
    default: return "date/time";
  }
}

std::optional<double> NumberOf(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

}  // namespace

JobTable::JobTable(const void* table, std::string path, std::shared_ptr<JobContext> context)
    : table_(table), path_(std::move(path)), context_(std::move(context)) {
  context_->used[AsTable(table_)];  // mark the table as visited
}

const std::filesystem::path& JobTable::file() const { return context_->file; }

bool JobTable::Has(std::string_view key) const { return AsTable(table_)->contains(key); }

std::string JobTable::TypeOf(std::string_view key) const {
  const toml::node* n = AsNode(Get(key));
  return n ? TypeName(*n) : std::string();
}

std::string JobTable::Where(std::string_view key) const {
  const toml::node* n = key.empty() ? nullptr : AsTable(table_)->get(key);
  const toml::source_region& r = n ? n->source() : AsTable(table_)->source();
  const std::string dotted = Dotted(path_, key);
  // The file's root has no name of its own: "job.toml:1:1", not "job.toml:1:1: []".
  return Location(*context_, r) + (dotted.empty() ? "" : ": [" + dotted + "]");
}

void JobTable::Fail(std::string_view key, const std::string& message) const {
  // A message from a reader that already names this place (it was given Where(key)) names it once.
  const std::string where = Where(key);
  std::string text = message;
  for (const std::string& prefix : {where + ": ", where + " ", where}) {
    if (const size_t at = text.find(prefix); at != std::string::npos) {
      text.erase(at, prefix.size());
      break;
    }
  }
  // "job.toml:1:1: a tune job needs ..." at the root, "job.toml:3:1: [tune] ..." at a table.
  throw InputError(where + (Dotted(path_, key).empty() ? ": " : " ") + text, Dotted(path_, key));
}

const void* JobTable::Get(std::string_view key) const {
  const toml::node* n = AsTable(table_)->get(key);
  if (n) context_->used[AsTable(table_)].emplace(key);
  return n;
}

const void* JobTable::Require(std::string_view key) const {
  const void* n = Get(key);
  if (!n) Fail({}, "missing required key '" + std::string(key) + "'");
  return n;
}

double JobTable::Number(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const auto v = NumberOf(n);
  if (!v) Fail(key, "expected a number, got " + AType(n));
  if (!std::isfinite(*v)) Fail(key, "expected a finite number");
  return *v;
}

double JobTable::Number(std::string_view key, double fallback) const {
  return Has(key) ? Number(key) : fallback;
}

double JobTable::Positive(std::string_view key, std::optional<double> fallback, bool allow_zero) const {
  if (!Has(key)) {
    if (fallback) return *fallback;
    Require(key);
  }
  const double v = Number(key);
  if (v < 0.0 || (!allow_zero && v == 0.0)) {
    std::ostringstream os;
    os << "expected a number " << (allow_zero ? ">= 0" : "> 0") << ", got " << v;
    Fail(key, os.str());
  }
  return v;
}

int64_t JobTable::Integer(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  if (auto i = n.as_integer()) return i->get();
  Fail(key, "expected an integer, got " + AType(n));
}

int64_t JobTable::Integer(std::string_view key, int64_t fallback) const {
  return Has(key) ? Integer(key) : fallback;
}

int JobTable::Int(std::string_view key, int fallback) const {
  if (!Has(key)) return fallback;
  const int64_t v = Integer(key);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    Fail(key, "expected an integer of at most " + std::to_string(std::numeric_limits<int>::max()) + " in size, got " +
                  std::to_string(v));
  }
  return static_cast<int>(v);
}

uint32_t JobTable::Seed(std::string_view key, uint32_t fallback) const {
  if (!Has(key)) return fallback;
  const int64_t v = Integer(key);
  if (v < 0 || v > static_cast<int64_t>(std::numeric_limits<uint32_t>::max())) {
    Fail(key, "expected a seed, an integer in 0 .. 4294967295, got " + std::to_string(v));
  }
  return static_cast<uint32_t>(v);
}

bool JobTable::Bool(std::string_view key, bool fallback) const {
  if (!Has(key)) return fallback;
  const toml::node& n = *AsNode(Require(key));
  if (auto b = n.as_boolean()) return b->get();
  Fail(key, "expected true or false, got " + AType(n));
}

std::string JobTable::String(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const auto s = n.as_string();
  if (!s) Fail(key, "expected a string, got " + AType(n));
  CheckText(key, s->get(), "");
  return s->get();
}

void JobTable::CheckText(std::string_view key, const std::string& text, const std::string& element) const {
  // Control characters (a "\u0000" escape) would be written raw into report.md and file names;
  // tabs and line breaks are text.
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      Fail(key, element + "holds the control character U+00" + std::string(1, "0123456789ABCDEF"[c >> 4]) +
                    "0123456789ABCDEF"[c & 15] + " at byte " + std::to_string(i) + ": a string here is text");
    }
  }
}

std::string JobTable::String(std::string_view key, std::string_view fallback) const {
  return Has(key) ? String(key) : std::string(fallback);
}

std::filesystem::path JobTable::InputFile(std::string_view key) const {
  const std::string name = String(key);
  if (name.empty()) Fail(key, "expected a file name, got an empty string");
  std::filesystem::path file(name);
  const toml::node* n = AsTable(table_)->get(key);
  // Relative to the job file, except for a name typed on the command line (--set).
  if (file.is_relative() && !(n && FromOverride(n->source()))) file = context_->file.parent_path() / file;
  // A folder would be opened and fail on its first read (exit 1, "Is a directory", no place); a
  // missing file is left to the reader, whose message says what to run first.
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (std::filesystem::is_directory(status)) Fail(key, "'" + Excerpt(file.string()) + "' is a folder, expected a file");
  // A device or a FIFO (/dev/zero, a named pipe) was read for ever, the memory growing without end.
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    Fail(key, "'" + Excerpt(file.string()) + "' is not a regular file (a device or a pipe), expected a data file");
  }
  context_->inputs.push_back({file, Where(key)});
  return file;
}

std::string JobTable::Choice(std::string_view key, const std::vector<std::string>& allowed,
                             std::string_view fallback) const {
  const std::string v = String(key, fallback);
  for (const auto& a : allowed) {
    if (a == v) return v;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "\"" : ", \"") + a + "\"";
  Fail(key, "unknown value \"" + Excerpt(v) + "\": expected one of " + list);
}

double JobTable::Quantity(std::string_view key, std::string_view si_unit) const {
  const toml::node& n = *AsNode(Require(key));
  double value = 0;
  std::string unit;
  if (const auto v = NumberOf(n)) {
    value = *v;
    unit = std::string(si_unit);
  } else if (auto s = n.as_string()) {
    // "3 ft/min": a number, then the unit.
    std::istringstream is(s->get());
    if (!(is >> value)) Fail(key, "expected a number with a unit such as \"3 ft/min\", got \"" + s->get() + "\"");
    std::getline(is, unit);
    const auto first = unit.find_first_not_of(' ');
    unit = first == std::string::npos ? std::string() : unit.substr(first);
    if (unit.empty()) unit = std::string(si_unit);
  } else if (auto t = n.as_table()) {
    const JobTable sub(t, Dotted(path_, key), context_);
    value = sub.Number("value");
    unit = sub.String("unit", si_unit);
  } else {
    Fail(key, "expected a number (SI), a string \"value unit\" or {value, unit}, got " + AType(n));
  }
  if (!std::isfinite(value)) Fail(key, "expected a finite value");
  try {
    units::CheckSameDimension(unit, si_unit, Where(key));
    return units::ToSi(value, unit);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(Where(key)) != std::string::npos) throw;
    Fail(key, what);
  }
}

double JobTable::Quantity(std::string_view key, std::string_view si_unit, double fallback) const {
  return Has(key) ? Quantity(key, si_unit) : fallback;
}

double JobTable::PositiveQuantity(std::string_view key, std::string_view si_unit, std::optional<double> fallback,
                                  bool allow_zero) const {
  if (!Has(key)) {
    if (fallback) return *fallback;
    Require(key);
  }
  const double v = Quantity(key, si_unit);
  if (v < 0.0 || (!allow_zero && v == 0.0)) {
    std::ostringstream os;
    os << "expected a quantity " << (allow_zero ? ">= 0" : "> 0") << ", got " << v << " " << si_unit;
    Fail(key, os.str());
  }
  return v;
}

void JobTable::RequireOrdered(std::string_view lower_key, double lower, std::string_view upper_key, double upper,
                              std::string_view si_unit) const {
  if (lower <= upper) return;
  std::ostringstream os;
  os << "is " << lower << " " << si_unit << ", above " << upper_key << " = " << upper << " " << si_unit
     << (Has(upper_key) ? " (" + Where(upper_key) + ")" : std::string(" (its default)"))
     << "; the lower limit must not exceed the upper one";
  Fail(Has(lower_key) ? lower_key : upper_key, os.str());
}

std::vector<double> JobTable::Quantities(std::string_view key, std::string_view si_unit) const {
  if (TypeOf(key) != "table") return Numbers(key);
  const JobTable sub = Table(key);
  std::vector<double> values = sub.Numbers("values");
  const std::string unit = sub.String("unit", si_unit);
  try {
    units::CheckSameDimension(unit, si_unit, sub.Where("unit"));
    for (double& v : values) v = units::ToSi(v, unit);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(sub.Where("unit")) != std::string::npos) throw;
    sub.Fail("unit", what);
  }
  return values;
}

std::vector<double> JobTable::Numbers(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of numbers, got " + AType(n));
  std::vector<double> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const auto v = NumberOf(*a->get(i));
    // Counted from 1, as the rows and the points of every other list message are.
    if (!v || !std::isfinite(*v)) Fail(key, "element " + std::to_string(i + 1) + " is not a finite number");
    out.push_back(*v);
  }
  return out;
}

std::vector<int64_t> JobTable::Integers(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of integers, got " + AType(n));
  std::vector<int64_t> out;
  for (size_t i = 0; i < a->size(); ++i) {
    auto v = a->get(i)->as_integer();
    if (!v) Fail(key, "element " + std::to_string(i + 1) + " is not an integer");
    out.push_back(v->get());
  }
  return out;
}

std::vector<std::vector<int64_t>> JobTable::IntegerRows(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of rows (arrays of integers), got " + AType(n));
  std::vector<std::vector<int64_t>> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::array* row = a->get(i)->as_array();
    if (!row) Fail(key, "row " + std::to_string(i + 1) + " is not an array of integers");
    out.emplace_back();
    for (size_t k = 0; k < row->size(); ++k) {
      auto v = row->get(k)->as_integer();
      if (!v) Fail(key, "row " + std::to_string(i + 1) + ", element " + std::to_string(k + 1) + " is not an integer");
      out.back().push_back(v->get());
    }
  }
  return out;
}

std::vector<int64_t> JobTable::IntegerOrIntegers(std::string_view key, int64_t fallback) const {
  if (!Has(key)) return {fallback};
  if (TypeOf(key) == "array") return Integers(key);
  return {Integer(key)};
}

std::vector<std::string> JobTable::Strings(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of strings, got " + AType(n));
  std::vector<std::string> out;
  for (size_t i = 0; i < a->size(); ++i) {
    auto v = a->get(i)->as_string();
    if (!v) Fail(key, "element " + std::to_string(i + 1) + " is not a string");
    CheckText(key, v->get(), "element " + std::to_string(i + 1) + " ");
    out.push_back(v->get());
  }
  return out;
}

JobTable JobTable::Table(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::table* t = n.as_table();
  if (!t) Fail(key, "expected a table, got " + AType(n));
  return JobTable(t, Dotted(path_, key), context_);
}

std::optional<JobTable> JobTable::OptionalTable(std::string_view key) const {
  if (!Has(key)) return std::nullopt;
  return Table(key);
}

std::vector<JobTable> JobTable::TableArray(std::string_view key) const {
  std::vector<JobTable> out;
  if (!Has(key)) return out;
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of tables ([[" + Dotted(path_, key) + "]]), got " + AType(n));
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = a->get(i)->as_table();
    if (!t) Fail(key, "element " + std::to_string(i + 1) + " is not a table");
    out.emplace_back(t, Dotted(path_, key) + "[" + std::to_string(i) + "]", context_);
  }
  return out;
}

std::vector<JobTable> JobTable::NonEmptyTableArray(std::string_view key, const std::string& message) const {
  std::vector<JobTable> out = TableArray(key);
  if (out.empty()) Fail(Has(key) ? key : std::string_view{}, message);
  return out;
}

std::vector<std::string> JobTable::ValuesAsToml(std::string_view key) const {
  const toml::node& n = *AsNode(Require(key));
  const toml::array* a = n.as_array();
  if (!a) Fail(key, "expected an array of values, got " + AType(n));
  std::vector<std::string> out;
  for (size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (e.is_table()) Fail(key, "element " + std::to_string(i) + " is a table: give numbers, strings, booleans or arrays");
    toml::table wrapper;
    wrapper.insert("v", e);
    std::ostringstream os;
    os << toml::toml_formatter(wrapper);
    std::string text = os.str();
    const size_t eq = text.find('=');
    text = text.substr(eq + 1);
    while (!text.empty() && (text.front() == ' ')) text.erase(text.begin());
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    out.push_back(text);
  }
  return out;
}

std::string JobTable::ValueAsToml(std::string_view key) const {
  toml::table wrapper;
  wrapper.insert("v", *AsNode(Require(key)));
  std::ostringstream os;
  os << toml::toml_formatter(wrapper);
  return os.str();
}

std::vector<std::string> JobTable::Keys() const {
  // toml++ keeps a table's keys sorted; a job means them in the order it writes them (an expression
  // model's definitions depend on the ones above), so sort back by where each key stands.
  std::vector<std::pair<std::pair<uint32_t, uint32_t>, std::string>> keys;
  for (const auto& [k, v] : *AsTable(table_)) {
    const auto& at = k.source().begin;
    keys.push_back({{at.line, at.column}, std::string(k.str())});
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (auto& [pos, key] : keys) out.push_back(std::move(key));
  return out;
}

namespace {

// Walks the document: a key of a visited table that nothing read is an error; so is a subtable
// that was never visited although its parent was.
void CheckTable(const JobContext& c, const toml::table& t, const std::string& path) {
  const auto it = c.used.find(&t);
  if (it == c.used.end()) return;
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (!it->second.count(key)) {
      throw InputError(Location(c, v.source()) + ": [" + Excerpt(Dotted(path, key)) +
                       "] unknown key (see `derrick <subcommand> --help` for the keys this job accepts)");
    }
    if (const toml::table* sub = v.as_table()) CheckTable(c, *sub, Dotted(path, key));
    if (const toml::array* arr = v.as_array()) {
      for (size_t i = 0; i < arr->size(); ++i) {
        if (const toml::table* sub = arr->get(i)->as_table()) {
          CheckTable(c, *sub, Dotted(path, key) + "[" + std::to_string(i) + "]");
        }
      }
    }
  }
}

}  // namespace

JobFile JobFile::Parse(std::string_view text, const std::filesystem::path& virtual_path) {
  JobFile f;
  f.context_ = std::make_shared<JobContext>();
  f.context_->file = virtual_path;
  f.context_->text = std::string(text);
  try {
    f.context_->root = toml::parse(f.context_->text, virtual_path.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << virtual_path.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": not valid TOML: " << e.description();
    throw InputError(os.str());
  }
  return f;
}

JobFile JobFile::Load(const std::filesystem::path& path) {
  // A folder, a device or a FIFO would read as an empty job ("missing required key 'name'") or
  // never end (/dev/zero); a job file is a small text file.
  constexpr std::uintmax_t kMaxJobBytes = 16u << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) {
    throw InputError(path.string() + ": is a folder; expected a job file (TOML)");
  }
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError(path.string() + ": is not a regular file; expected a job file (TOML)");
  }
  if (std::filesystem::exists(status) && std::filesystem::file_size(path, ec) > kMaxJobBytes) {
    throw InputError(path.string() + ": is " + std::to_string(std::filesystem::file_size(path, ec)) +
                     " bytes; a job file (TOML) is at most 16 MiB (data go in the files it names)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the job file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path);
}

std::string JobFile::OverrideKey(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) return "";
  const auto trim = [](const std::string& t) {
    const size_t a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  const std::string key = assignment.substr(0, eq);
  std::string dotted;
  for (size_t at = 0; at <= key.size();) {
    const size_t dot = std::min(key.find('.', at), key.size());
    dotted += (at == 0 ? "" : ".") + trim(key.substr(at, dot - at));
    at = dot + 1;
  }
  return dotted;
}

void JobFile::Override(const std::string& assignment, OverrideOrigin origin) {
  // The values' source path is the whole assignment (Location() shortens it when it quotes it);
  // the messages here quote it short.
  const std::string source =
      std::string(origin == OverrideOrigin::kSweep ? kSweepSource : kOverrideSource) + assignment;
  const std::string where = Excerpt(source);
  const size_t eq = assignment.find('=');
  auto trim = [](std::string t) {
    const size_t a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  if (eq == std::string::npos) throw InputError(where + ": expected key=value");
  const std::string key = trim(assignment.substr(0, eq)), value = trim(assignment.substr(eq + 1));
  std::vector<std::string> segments;
  for (size_t at = 0; at <= key.size();) {
    const size_t dot = std::min(key.find('.', at), key.size());
    segments.push_back(trim(key.substr(at, dot - at)));
    if (segments.back().empty()) throw InputError(where + ": the key '" + key + "' has an empty part");
    at = dot + 1;
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, source);
  } catch (const toml::parse_error& e) {
    // A value written as a TOML table, array or quoted string that does not parse is a mistake in
    // it, not a bare word: taken as a string, it was reported as the wrong type ("expected a table,
    // got a string") for an inline table with a key twice.
    if (!value.empty() && std::string_view("{[\"'").find(value.front()) != std::string_view::npos) {
      throw InputError(where + ": the value is not valid TOML (" + std::string(e.description()) + ")");
    }
    parsed = toml::table{};
  }
  if (!parsed.contains("v") || parsed.size() != 1) {
    // Not a TOML value (a path, a bare word): the text itself, as a string.
    // Parsed again from its TOML spelling, so that the node carries the assignment as its source.
    std::ostringstream quoted;
    quoted << toml::value<std::string>(value);
    parsed = toml::parse("v = " + quoted.str(), source);
  }
  toml::node* node = &context_->root;
  for (size_t i = 0; i + 1 < segments.size(); ++i) {
    const std::string& seg = segments[i];
    if (toml::table* t = node->as_table()) {
      toml::node* next = t->get(seg);
      if (!next) {
        // A table the assignment creates carries the assignment as its source, as the value does,
        // so that an error in it names the --set and not the file's line 0.
        toml::table created = toml::parse("t = {}", source);
        next = &t->insert_or_assign(seg, std::move(*created.get("t"))).first->second;
      }
      node = next;
    } else if (toml::array* a = node->as_array()) {
      size_t index = 0;
      try {
        size_t used = 0;
        index = std::stoul(seg, &used);
        if (used != seg.size()) throw std::invalid_argument(seg);
      } catch (const std::exception&) {
        throw InputError(where + ": '" + seg + "' indexes an array: expected 0 ... " + std::to_string(a->size() - 1));
      }
      if (index >= a->size()) {
        throw InputError(where + ": the array has " + std::to_string(a->size()) + " entries, no " + seg);
      }
      node = a->get(index);
    } else {
      throw InputError(where + ": '" + seg + "' is a " + TypeName(*node) + ", not a table");
    }
  }
  toml::table* last = node->as_table();
  if (!last) throw InputError(where + ": '" + segments[segments.size() - 2] + "' is a " + TypeName(*node) + ", not a table");
  last->insert_or_assign(segments.back(), std::move(*parsed.get("v")));
  context_->overrides.push_back(assignment);
  context_->override_origins.push_back(origin);
}

JobTable JobFile::root() const { return JobTable(&context_->root, "", context_); }
void JobFile::CheckAllKeysUsed() const { CheckTable(*context_, context_->root, ""); }
const std::filesystem::path& JobFile::path() const { return context_->file; }
const std::string& JobFile::text() const { return context_->text; }
const std::vector<std::string>& JobFile::overrides() const { return context_->overrides; }
JobFile JobFile::Fresh() const {
  JobFile f = Parse(context_->text, context_->file);
  for (size_t i = 0; i < context_->overrides.size(); ++i) f.Override(context_->overrides[i], context_->override_origins[i]);
  return f;
}
void JobFile::Erase(std::string_view key) { context_->root.erase(key); }
std::vector<NamedInput> JobFile::inputs() const {
  std::vector<NamedInput> all{NamedInput(context_->file)};
  all.insert(all.end(), context_->inputs.begin(), context_->inputs.end());
  return all;
}

std::string ReadFileSafeName(const JobTable& table, std::string_view key) {
  table.String(key);  // required: throws naming the key when it is absent
  return ReadFileSafeName(table, key, "");
}

std::string ReadFileSafeName(const JobTable& table, std::string_view key, std::string_view fallback) {
  std::string name = table.String(key, fallback);
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
  if (!ok) table.Fail(key, "must be letters, digits, '_', '-' or '.', as it names an output file or folder");
  if (name == "." || name == "..") table.Fail(key, "'" + name + "' names a folder, not an output file or folder of its own");
  // Output names are built from it ("bode_<name>.csv.tmp-<pid>-<n>"): 100 characters leave room
  // in a file system's 255-byte name (252 failed at the write, exit 1).
  if (name.size() > 100) {
    table.Fail(key, "is " + std::to_string(name.size()) + " characters long; at most 100, as it names output files");
  }
  return name;
}

std::string ReadUniqueFileSafeName(const JobTable& table, std::string_view key, std::vector<std::string>& seen) {
  std::string name = ReadFileSafeName(table, key);
  if (std::find(seen.begin(), seen.end(), name) != seen.end()) {
    table.Fail(key, "'" + name + "' is the name of an earlier table too: each needs its own (files are named after it)");
  }
  seen.push_back(name);
  return name;
}

}  // namespace derrick::app
