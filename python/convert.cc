#include "convert.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>
#include <system_error>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"

namespace derrick::python {
namespace fs = std::filesystem;
namespace {

std::string Join(const std::vector<std::string>& path) {
  std::string s;
  for (const std::string& p : path) s += (s.empty() ? "" : ".") + p;
  return s;
}

bool IsMapping(py::handle v) {
  if (py::isinstance<py::dict>(v)) return true;
  // Mappings that are not dicts (a pandas DataFrame, a Mapping subclass): items() and keys().
  return !py::isinstance<py::str>(v) && py::hasattr(v, "items") && py::hasattr(v, "keys");
}

bool IsArray(py::handle v) { return py::isinstance<py::array>(v); }

bool IsList(py::handle v) { return py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v); }

bool IsTableList(py::handle v) {
  if (!IsList(v)) return false;
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(v);
  if (seq.size() == 0) return false;
  for (py::handle e : seq) {
    if (!IsMapping(e)) return false;
  }
  return true;
}

std::string TomlString(const std::string& text) {
  std::string s = "\"";
  for (unsigned char c : text) {
    switch (c) {
      case '"': s += "\\\""; break;
      case '\\': s += "\\\\"; break;
      case '\n': s += "\\n"; break;
      case '\t': s += "\\t"; break;
      case '\r': s += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          s += buf;
        } else {
          s += static_cast<char>(c);
        }
    }
  }
  return s + "\"";
}

// A quoted key is a basic string (TOML 1.0), so it is escaped as one.
std::string TomlKey(const std::string& key) {
  static const std::regex bare("[A-Za-z0-9_-]+");
  return std::regex_match(key, bare) ? key : TomlString(key);
}

class TomlWriter {
 public:
  explicit TomlWriter(std::vector<InMemoryTable>* tables) : tables_(tables) {}

  // The key/value lines of `table` first, then its sub-tables and arrays of tables: TOML wants a
  // table's own keys before any [header] below it. `header` is the table's TOML path (TOML's
  // [[a]] ... [a.b] means the last element of a), `path` the same with array indices, which
  // names the table in messages and in-memory files (experiment.0.file).
  void Table(const py::handle table, const std::vector<std::string>& header, const std::vector<std::string>& path) {
    CheckDepth(path);
    std::vector<std::pair<std::string, py::object>> deferred;
    for (const auto& [k, v] : Items(table, path)) {
      std::vector<std::string> key_path = path;
      key_path.push_back(k);
      const py::object value = Plain(v);
      if (k == "file" && IsTable(value)) {
        if (IsArray(value) && !Contains(table, "header")) {
          throw py::value_error(Join(key_path) + ": a 2-D array has no column names: give header = [\"name [unit]\", ...] beside it, or a dict of columns");
        }
        const std::string file = "python-memory/" + Join(key_path) + ".csv";
        tables_->push_back({file, TableToCsv(value, Join(key_path))});
        out_ << TomlKey(k) << " = " << TomlString(file) << "\n";
      } else if (IsMapping(value) || IsTableList(value)) {
        deferred.emplace_back(k, value);
      } else {
        out_ << TomlKey(k) << " = " << Value(value, key_path) << "\n";
      }
    }
    for (const auto& [k, v] : deferred) {
      std::vector<std::string> sub_header = header, sub_path = path;
      sub_header.push_back(k);
      sub_path.push_back(k);
      std::string text;
      for (const std::string& p : sub_header) text += (text.empty() ? "" : ".") + TomlKey(p);
      if (IsMapping(v)) {
        out_ << "\n[" << text << "]\n";
        Table(v, sub_header, sub_path);
      } else {
        size_t i = 0;
        for (py::handle e : py::reinterpret_borrow<py::sequence>(v)) {
          out_ << "\n[[" << text << "]]\n";
          std::vector<std::string> element_path = sub_path;
          element_path.push_back(std::to_string(i++));
          Table(e, sub_header, element_path);
        }
      }
    }
  }

  std::string text() const { return out_.str(); }

 private:
  static std::vector<std::pair<std::string, py::object>> Items(py::handle table, const std::vector<std::string>& path) {
    std::vector<std::pair<std::string, py::object>> items;
    for (py::handle item : table.attr("items")()) {
      const py::tuple kv = py::reinterpret_borrow<py::tuple>(item);
      if (!py::isinstance<py::str>(kv[0])) {
        throw py::value_error((path.empty() ? std::string("job") : Join(path)) + ": key " +
                              py::repr(kv[0]).cast<std::string>() + " is not a string");
      }
      items.emplace_back(kv[0].cast<std::string>(), py::reinterpret_borrow<py::object>(kv[1]));
    }
    return items;
  }

  // A job nests a few levels; a dict or list that contains itself would recurse until the stack
  // overflows, and one nested 1e5 deep took minutes (every level copies its path).
  static void CheckDepth(const std::vector<std::string>& path) {
    constexpr size_t kMaxDepth = 64;
    if (path.size() > kMaxDepth) {
      std::vector<std::string> start(path.begin(), path.begin() + 8);
      throw py::value_error(Join(start) + "...: nested deeper than " + std::to_string(kMaxDepth) +
                            " levels (does a dict or list contain itself?)");
    }
  }

  static bool Contains(py::handle table, const char* key) { return table.attr("__contains__")(key).cast<bool>(); }

  // NumPy scalars and 0-d arrays as Python scalars, paths as strings, other arrays as lists
  // (except a table under `file`, which the caller takes as it is).
  static py::object Plain(py::handle v) {
    if (IsArray(v) && py::reinterpret_borrow<py::array>(v).ndim() == 0) return v.attr("item")();
    if (py::hasattr(v, "dtype") && py::hasattr(v, "item") && !IsArray(v)) return v.attr("item")();  // numpy.float32, ...
    if (py::isinstance(v, py::module_::import("os").attr("PathLike"))) return py::str(py::module_::import("os").attr("fspath")(v));
    return py::reinterpret_borrow<py::object>(v);
  }

  std::string Value(py::handle raw, const std::vector<std::string>& path) {
    CheckDepth(path);
    const py::object v = Plain(raw);
    if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
    if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
    if (py::isinstance<py::float_>(v)) {
      std::string s = FormatDouble(v.cast<double>());
      if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // "5" would be a TOML integer
      return s;
    }
    if (py::isinstance<py::str>(v)) return TomlString(v.cast<std::string>());
    if (IsArray(v)) return Value(v.attr("tolist")(), path);
    if (IsList(v)) {
      std::string s = "[";
      size_t i = 0;
      for (py::handle e : py::reinterpret_borrow<py::sequence>(v)) {
        std::vector<std::string> p = path;
        p.push_back(std::to_string(i));
        s += (i++ ? ", " : "") + Value(e, p);
      }
      return s + "]";
    }
    if (IsMapping(v)) {
      std::string s = "{";
      size_t i = 0;
      for (const auto& [k, e] : Items(v, path)) {
        std::vector<std::string> p = path;
        p.push_back(k);
        s += (i++ ? ", " : "") + TomlKey(k) + " = " + Value(e, p);
      }
      return s + "}";
    }
    if (v.is_none()) throw py::value_error(Join(path) + ": None has no TOML value; leave the key out");
    throw py::value_error(Join(path) + ": a " + py::str(v.get_type().attr("__name__")).cast<std::string>() +
                          " has no TOML value (numbers, strings, booleans, lists and dicts do)");
  }

  std::vector<InMemoryTable>* tables_;
  std::ostringstream out_;
};

// Values in a CSV row: the shortest round-trip text, NaN as "nan" (the reader's null).
void AppendNumber(std::string& row, double v) { row += FormatDouble(v); }

std::string CsvHeaderCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string s = "\"";
  for (char c : cell) s += c == '"' ? std::string("\"\"") : std::string(1, c);
  return s + "\"";
}

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

bool IsTable(py::handle value) {
  if (IsArray(value)) return py::reinterpret_borrow<py::array>(value).ndim() == 2;
  if (!IsMapping(value)) return false;
  // A mapping counts as a table when its values are columns, not job keys.
  for (py::handle item : value.attr("items")()) {
    const py::handle v = py::reinterpret_borrow<py::tuple>(item)[1];
    return IsArray(v) || (py::isinstance<py::tuple>(v) && py::len(v) == 2) || IsList(v) ||
           py::hasattr(v, "to_numpy");
  }
  return false;
}

std::string TableToCsv(py::handle table, const std::string& where) {
  using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
  std::string text;
  if (IsArray(table)) {
    const Doubles a = py::cast<Doubles>(table);
    if (a.ndim() != 2 || a.shape(0) < 1 || a.shape(1) < 1) throw py::value_error(where + ": expected a 2-D array (rows × columns)");
    const auto m = a.unchecked<2>();
    for (py::ssize_t i = 0; i < m.shape(0); ++i) {
      for (py::ssize_t j = 0; j < m.shape(1); ++j) {
        if (j) text += ',';
        AppendNumber(text, m(i, j));
      }
      text += '\n';
    }
    return text;
  }
  std::vector<std::string> header;
  std::vector<Doubles> columns;
  for (py::handle item : table.attr("items")()) {
    const py::tuple kv = py::reinterpret_borrow<py::tuple>(item);
    std::string name = py::str(kv[0]).cast<std::string>();
    py::object values = py::reinterpret_borrow<py::object>(kv[1]);
    // {"u": (values, "N.m")}: the unit beside the values.
    if (py::isinstance<py::tuple>(values) && py::len(values) == 2 && py::isinstance<py::str>(values[py::int_(1)])) {
      name += " [" + values[py::int_(1)].cast<std::string>() + "]";
      values = values[py::int_(0)];
    }
    Doubles column;
    try {
      column = py::cast<Doubles>(py::module_::import("numpy").attr("asarray")(values, "float64"));
    } catch (const py::error_already_set&) {
      throw py::value_error(where + ": column '" + name + "' is not an array of numbers");
    }
    if (column.ndim() != 1) throw py::value_error(where + ": column '" + name + "' is not 1-D");
    if (!columns.empty() && column.shape(0) != columns.front().shape(0)) {
      throw py::value_error(where + ": column '" + name + "' has " + std::to_string(column.shape(0)) + " values, '" +
                            header.front() + "' " + std::to_string(columns.front().shape(0)));
    }
    header.push_back(name);
    columns.push_back(std::move(column));
  }
  if (columns.empty()) throw py::value_error(where + ": the table has no columns");
  for (size_t j = 0; j < header.size(); ++j) text += (j ? "," : "") + CsvHeaderCell(header[j]);
  text += '\n';
  const py::ssize_t rows = columns.front().shape(0);
  for (py::ssize_t i = 0; i < rows; ++i) {
    for (size_t j = 0; j < columns.size(); ++j) {
      if (j) text += ',';
      AppendNumber(text, columns[j].at(i));
    }
    text += '\n';
  }
  return text;
}

std::string DictToToml(const py::dict& job, std::vector<InMemoryTable>* tables) {
  TomlWriter writer(tables);
  writer.Table(job, {}, {});
  return writer.text();
}

py::object JsonToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& e : j) l.append(JsonToPython(e));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = JsonToPython(v);
      return std::move(d);
    }
    default: return py::none();  // binary and discarded values: never in derrick's files
  }
}

py::dict ReadCsvFolder(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  py::dict out;
  for (const fs::path& file : files) {
    py::dict columns;
    try {
      io::CsvOptions o;
      o.delimiter = ',';
      o.to_si = false;  // the values as the job wrote them, under their header's unit
      const io::Dataset d = io::ReadCsvDataset(file, o);
      for (const io::Channel& c : d.channels) {
        const std::string key = c.source_unit.empty() ? c.name : c.name + " [" + c.source_unit + "]";
        columns[py::str(key)] = py::array_t<double>(static_cast<py::ssize_t>(c.values.size()), c.values.data());
      }
    } catch (const InputError&) {
      // A table with text cells (a sweep's string keys, a fit's model names): Python's csv reader,
      // each column an array where it holds numbers only, else its strings.
      columns = py::dict();
      const py::module_ csv = py::module_::import("csv");
      const py::object f = py::module_::import("builtins").attr("open")(file.string(), "r", -1, "utf-8", py::none(), "");
      const py::list rows = py::list(csv.attr("reader")(f));
      f.attr("close")();
      if (rows.empty()) continue;
      const py::list head = rows[0];
      for (size_t j = 0; j < head.size(); ++j) {
        py::list cells;
        for (size_t i = 1; i < rows.size(); ++i) {
          const py::list row = rows[i];
          cells.append(j < row.size() ? row[j] : py::str(""));
        }
        py::object column = cells;
        try {
          column = py::module_::import("numpy").attr("asarray")(cells, "float64");
        } catch (const py::error_already_set&) {
        }
        columns[head[j]] = column;
      }
    }
    out[py::str(file.stem().string())] = columns;
  }
  return out;
}

}  // namespace derrick::python
