#include "job/experiment_spec.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "derrick/input_error.h"
#include "derrick/number_format.h"
#include "derrick/io/text.h"
#include "derrick/io/csv_dataset.h"
#include "derrick/io/las_reader.h"
#include "derrick/io/mat_reader.h"
#include "derrick/io/preprocessing.h"
#include "derrick/io/spike_repair.h"
#include "derrick/number_format.h"
#include "derrick/io/witsml_reader.h"
#include "derrick/units/units.h"
#include "identify/prototype_logs.h"
#include "job/first_repeat.h"

namespace derrick::app {
namespace {

std::string FormatOf(const JobTable& t, const std::filesystem::path& file) {
  const std::string format = t.Choice("format", {"auto", "csv", "las", "witsml", "mat"}, "auto");
  if (format != "auto") return format;
  const std::string ext = io::ToLower(file.extension().string());
  if (ext == ".csv" || ext == ".txt") return "csv";
  if (ext == ".las") return "las";
  if (ext == ".xml" || ext == ".witsml") return "witsml";
  if (ext == ".mat") return "mat";
  t.Fail("file", "cannot tell the format from the extension '" + ext + "': give format = \"csv\" | \"las\" | \"witsml\" | \"mat\"");
  return "";
}

thread_local const std::map<std::filesystem::path, std::string>* in_memory_tables = nullptr;

// The CSV text handed over in memory for `file`, or null.
const std::string* InMemoryTable(const std::filesystem::path& file) {
  if (in_memory_tables == nullptr) return nullptr;
  const auto it = in_memory_tables->find(file.lexically_normal());
  return it == in_memory_tables->end() ? nullptr : &it->second;
}


// A record's sample time: from 1 ns (faster than any drilling or laboratory logger) to 1e6 s (11.6
// days a sample). Outside it the times overflowed or underflowed (1e307 s: "the index is not
// finite" at row 19; 1e-308 s: NaN Bode points with exit 0).
constexpr double kLeastSampleTime = 1e-9, kMostSampleTime = 1e6;

bool SampleTimeInRange(double ts) { return ts >= kLeastSampleTime && ts <= kMostSampleTime; }

std::string SampleTimeRange() { return "expected 1e-09 s ... 1e+06 s"; }

// [experiment] sample_time, when given (0 when not).
double ReadSampleTime(const JobTable& t) {
  const double ts = t.Positive("sample_time", 0.0, true);
  if (t.Has("sample_time") && !SampleTimeInRange(ts)) {
    t.Fail("sample_time", FormatNumber(ts, 6) + " s is not a sample time a log has: " + SampleTimeRange());
  }
  return ts;
}

// A sample 1e12 times the channel's 99th-percentile magnitude is a corrupt cell, not a
// measurement: no sensor has that range, and the fit works around it (one 1e308 in y was reported
// as "the input does not excite the model"). The percentile, not the median, so that a channel at
// rest most of the record is not taken for corrupt where it moves; before any detrend, which
// spreads one such cell over every sample.
void CheckNoCorruptCell(const JobTable& t, const io::Dataset& d, const std::vector<std::string>& channels) {
  for (const std::string& c : channels) {
    const std::vector<double>& v = d.Find(c).values;
    if (v.empty()) continue;
    std::vector<double> size(v.size());
    for (size_t k = 0; k < v.size(); ++k) size[k] = std::abs(v[k]);
    const size_t p99 = std::min(size.size() - 1, size.size() * 99 / 100);
    std::nth_element(size.begin(), size.begin() + static_cast<std::ptrdiff_t>(p99), size.end());
    const double typical = size[p99];
    const auto far = std::max_element(v.begin(), v.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
    if (typical > 0.0 && std::abs(*far) > 1e12 * typical) {
      const double ratio = std::abs(*far) / typical;
      t.Fail("file", "'" + c + "' has " + FormatNumber(*far, 6) + " at " + d.index_name + " = " +
                         FormatNumber(d.index[static_cast<size_t>(far - v.begin())], 6) + ", " +
                         (std::isfinite(ratio) ? FormatNumber(ratio, 3) : std::string("over 1e+300")) +
                         " times the size of 99 % of its samples (" + FormatNumber(typical, 6) +
                         "): a corrupt cell, not a sample (repair or remove it; spike_repair takes spikes)");
    }
  }
}

}  // namespace

ScopedInMemoryTables::ScopedInMemoryTables(const std::map<std::filesystem::path, std::string>* tables)
    : previous_(in_memory_tables) {
  in_memory_tables = tables;
}

ScopedInMemoryTables::~ScopedInMemoryTables() { in_memory_tables = previous_; }

io::Dataset LoadDataset(const JobTable& t) {
  if (t.Has("generate")) {
    if (t.Has("file")) t.Fail("generate", "give either generate or file");
    const std::string what = t.Choice("generate", {"prototype_case1", "prototype_case2"}, "prototype_case1");
    PrototypeLogSpec s;
    s.experiment_case = what == "prototype_case1" ? 1 : 2;
    s.duration = t.Positive("duration", s.duration);
    s.log_interval = t.Positive("log_interval", s.log_interval);
    s.load_mass = t.Positive("load_mass", s.load_mass);
    s.seed = t.Seed("seed", s.seed);
    return GeneratePrototypeLog(s);
  }
  const std::filesystem::path file = t.InputFile("file");
  const std::string format = FormatOf(t, file);
  // units = {column = "unit"}: every format. Each spelling is checked here, at its line in the job;
  // a key that names no column of the file is the reader's error (it knows the columns).
  std::map<std::string, std::string> units;
  if (const auto u = t.OptionalTable("units")) {
    for (const std::string& column : u->Keys()) {
      const std::string unit = u->String(column);
      try {
        units::LookupUnit(unit);
      } catch (const InputError& e) {
        u->Fail(column, e.what());
      }
      units[column] = unit;
    }
  }
  // Curves whose unit derrick does not know are kept unconverted (Channel::unit_unknown): only the
  // columns a job uses must have a known unit, and UseChannel checks those.
  io::Dataset d;
  // The readers name the data file and its line; the job's key that named the file goes first, so
  // the user sees which experiment (or [data]) it was.
  try {
  if (format == "csv") {
    io::CsvOptions o;
    o.index_column = t.String("index_column", "");
    o.sample_time = ReadSampleTime(t);
    o.column_units = units;
    o.skip_unknown_units = true;
    if (t.Has("header")) {
      o.header = t.Strings("header");
      if (o.header.empty()) t.Fail("header", "name the file's columns, \"name [unit]\" each");
      // A name twice leaves it open which column a channel is (a file's own header line is checked so).
      const auto name_of = [](const std::string& entry) {  // "name [unit]" -> "name"
        std::string n = entry.substr(0, entry.find('['));
        while (!n.empty() && n.back() == ' ') n.pop_back();
        return n;
      };
      for (size_t i = 0; i < o.header.size(); ++i) {
        const std::string name = name_of(o.header[i]);
        for (size_t j = 0; j < i; ++j) {
          if (name_of(o.header[j]) == name) {
            t.Fail("header", "names the column '" + name + "' twice (entries " + std::to_string(j + 1) + " and " +
                                 std::to_string(i + 1) + ")");
          }
        }
      }
    }
    const std::string* text = InMemoryTable(file);
    d = text != nullptr ? io::ParseCsvDataset(*text, file.string(), o) : io::ReadCsvDataset(file, o);
  } else if (format == "las") {
    d = io::ReadLas(file, {.units = units, .skip_unknown_units = true});
  } else if (format == "mat") {
    io::MatOptions o;
    o.index_variable = t.String("index_column", "");
    o.sample_time = ReadSampleTime(t);
    o.sample_time_variable = t.String("sample_time_variable", "");
    o.sample_rate_variable = t.String("sample_rate_variable", "");
    o.units = units;
    d = io::ReadMatDataset(file, o);
  } else {
    std::vector<io::Dataset> logs = io::ReadWitsmlLogs(file, {.skip_unknown_units = true, .units = units});
    const size_t count = logs.size();
    if (t.Has("log_number")) {
      // Logs that share a name (two runs of one wellbore) can only be told apart by their place.
      if (t.Has("log")) t.Fail("log_number", "give either log or log_number");
      const int64_t k = t.Integer("log_number");
      if (k < 1 || k > static_cast<int64_t>(count)) {
        t.Fail("log_number", "expected 1 .. " + std::to_string(count) + " (the file holds " + std::to_string(count) +
                                 " logs), got " + std::to_string(k));
      }
      d = std::move(logs[static_cast<size_t>(k - 1)]);
    } else if (!t.Has("log")) {
      if (count != 1) t.Fail("file", "holds " + std::to_string(count) + " logs: choose one with log = \"name\"");
      d = std::move(logs.front());
    } else {
      const std::string name = t.String("log");
      std::vector<size_t> named;
      for (size_t k = 0; k < count; ++k) {
        if (logs[k].name == name) named.push_back(k + 1);
      }
      if (named.empty()) t.Fail("log", "no log named '" + name + "' in the file");
      // The first of them was read without a word.
      if (named.size() > 1) {
        std::string which;
        for (size_t k : named) which += (which.empty() ? "" : ", ") + std::to_string(k);
        t.Fail("log", std::to_string(named.size()) + " logs of the file are named '" + name + "' (logs " + which + " of " +
                          std::to_string(count) + "): choose one with log_number = ...");
      }
      d = std::move(logs[named.front() - 1]);
    }
  }
  } catch (const InputError& e) {
    const std::string what = e.what();
    // Already at a job key: a line of the job file, or a value set on the command line.
    if (what.find(t.file().string() + ":") != std::string::npos || what.rfind("(--set ", 0) == 0) throw;
    // A units-map key that names no column: the reader knows the columns, the job knows the line.
    const bool about_units = what.find("the units map") != std::string::npos ||
                             what.find("units = {...} gives a unit") != std::string::npos;
    if (t.Has("units") && about_units) t.Fail("units", what);
    t.Fail("file", what);
  }
  // Every use of a log (a time step, a depth interval, a fit) needs two rows; one row would
  // otherwise surface later as a vaguer "no uniform time step" or "too few samples".
  if (d.rows() < 2) {
    t.Fail("file", d.source + ": holds only " + std::to_string(d.rows()) + (d.rows() == 1 ? " data row" : " data rows") +
                       "; expected at least 2 rows (a time step or a depth interval needs two)");
  }
  return d;
}

io::Channel UseChannel(const JobTable& t, std::string_view key, const std::string& name, const io::Dataset& data,
                       std::string_view expected_si, bool allow_index) {
  io::Channel c;
  try {
    c = allow_index ? data.Column(name) : data.Find(name);
  } catch (const InputError& e) {
    t.Fail(key, e.what());
  }
  if (c.unit_unknown()) {
    t.Fail(key, (data.header_where.empty() ? data.source : data.header_where) + ": the column '" + name + "' has the unit '" + c.source_unit +
                    "', which derrick does not know (derrick/units/units.h), so its values cannot be used; "
                    "give its unit in the same table: units = {\"" + name + "\" = \"...\"}");
  }
  // No unit at all where a quantity is expected: taking the numbers as SI would read a ROP in ft/h
  // as m/s (every row then failed a filter, and the message blamed the filter).
  if (!expected_si.empty() && expected_si != "1" && c.unit.empty()) {
    t.Fail(key, (data.header_where.empty() ? data.source : data.header_where) + ": the column '" + name +
                    "' has no unit; expected a unit of " + std::string(expected_si) +
                    " here: give it in the same table, units = {\"" + name + "\" = \"...\"}");
  }
  if (!expected_si.empty() && !c.unit.empty() && c.unit != expected_si) {
    t.Fail(key, data.source + ": the column '" + name + "' is in '" + c.source_unit + "' (SI: " + c.unit +
                    "); expected a unit of " + std::string(expected_si) +
                    " here (or give the column's true unit in units = {...})");
  }
  return c;
}

std::vector<io::SpikeRepairReport> PrepareDataset(const JobTable& t, io::Dataset& d,
                                                  const std::vector<std::string>& channels) {
  // Spikes first, on the whole record: their repair keeps the integral, which needs the glitch's
  // neighbours, and a segment boundary may cut through a glitch.
  std::vector<io::SpikeRepairReport> spikes;
  for (const JobTable& sp : t.TableArray("spikes")) {
    const std::string channel = sp.String("channel");
    UseChannel(sp, "channel", channel, d);
    io::SpikeRepairOptions o;
    o.below = sp.Number("below", o.below);
    o.above = sp.Number("above", o.above);
    o.threshold = sp.Number("threshold", 0.0);
    o.window = sp.Int("window", o.window);
    o.max_spread = sp.Int("max_spread", o.max_spread);
    try {
      spikes.push_back(io::RepairSpikes(d, channel, o));
    } catch (const InputError& e) {
      sp.Fail({}, e.what());
    }
  }
  // Row numbers with a known sample time are times from the file's first row before anything
  // selects from them: `segment` is then in seconds, and a record keeps its original times in the
  // outputs (it restarted at 0). Without a sample time the index stays the row number.
  if (d.index_kind == io::IndexKind::kSample) {
    const double ts = d.sample_time > 0.0 ? d.sample_time : ReadSampleTime(t);
    if (ts > 0.0) {
      for (double& i : d.index) i *= ts;  // the row's number in the file (a piece keeps its own)
      d.sample_time = ts;
      d.index_kind = io::IndexKind::kTime;
      d.index_name = "time";
      d.index_unit = "s";
    }
  }
  if (t.Has("rows")) {
    // By row position (0 = the file's first data row), whatever the index.
    if (t.Has("segment")) t.Fail("rows", "give either rows = [first, last] or segment = [from, to]");
    const std::vector<int64_t> r = t.Integers("rows");
    if (r.size() != 2 || r[0] < 0 || r[1] <= r[0] || r[1] >= static_cast<int64_t>(d.rows())) {
      t.Fail("rows", "must be [first, last] with 0 <= first < last < " + std::to_string(d.rows()) + " (the file's rows)");
    }
    d = io::SelectSegment(d, d.index[static_cast<size_t>(r[0])], d.index[static_cast<size_t>(r[1])]);
  }
  if (t.Has("segment")) {
    const std::vector<double> seg = t.Numbers("segment");
    if (seg.size() != 2 || !(seg[1] > seg[0])) t.Fail("segment", "must be [from, to] with to > from");
    // A segment reaching past the data was cut to it without a word (as rows past the last row
    // are refused; [3, 100] s ran on a log that ends at 5.98 s). Up to a step and a half past
    // either end is that end: [60, 100] s of a log sampled at 0.02 s up to 99.98 s means its end.
    if (d.rows() >= 2) {
      const auto [lo, hi] = std::minmax_element(d.index.begin(), d.index.end());
      const double slack = 1.5 * (*hi - *lo) / static_cast<double>(d.rows() - 1);
      if (seg[0] < *lo - slack || seg[1] > *hi + slack) {
        t.Fail("segment", "[" + FormatNumber(seg[0], 6) + ", " + FormatNumber(seg[1], 6) + "] " + d.index_unit +
                              " reaches past the data, which run from " + FormatNumber(*lo, 6) + " to " + FormatNumber(*hi, 6) +
                              " " + d.index_unit + ": give a segment within them");
      }
    }
    try {
      d = io::SelectSegment(d, seg[0], seg[1]);
    } catch (const InputError& e) {
      t.Fail("segment", e.what());
    }
  }
  const std::string nulls = t.Choice("nulls", {"interpolate", "remove", "fail"}, "fail");
  try {
    d = io::HandleNulls(d,
                        nulls == "interpolate" ? io::NullPolicy::kInterpolate
                        : nulls == "remove"    ? io::NullPolicy::kRemoveRows
                                               : io::NullPolicy::kFail,
                        channels);
  } catch (const InputError& e) {
    // The data file names the row; the key says what the job can do about it.
    t.Fail(t.Has("nulls") ? "nulls" : "file", std::string(e.what()) +
                                               (nulls == "fail" ? " (nulls = \"interpolate\" or \"remove\" would take it)" : ""));
  }
  if (t.Has("resample")) {
    try {
      d = io::Resample(d, t.Positive("resample"));
    } catch (const InputError& e) {
      t.Fail("resample", e.what());
    }
  }
  if (d.sample_time <= 0.0) {
    const double ts = ReadSampleTime(t);
    if (ts <= 0.0) t.Fail({}, "the data have no uniform time step: give sample_time (s) or resample");
    d.sample_time = ts;
  }
  if (!SampleTimeInRange(d.sample_time)) {
    // The file's own time step (its time column, or a .mat file's rate).
    t.Fail(TimeStepKey(t), "the data's time step is " + FormatNumber(d.sample_time, 6) +
                                                             " s, not one a log has (" + SampleTimeRange() +
                                                             "): check the time column's unit");
  }
  if (d.index_kind == io::IndexKind::kSample) {
    // Row numbers with a sample time: time from the first row, for plots and the CSV outputs.
    for (size_t k = 0; k < d.index.size(); ++k) d.index[k] = d.sample_time * static_cast<double>(k);
    d.index_kind = io::IndexKind::kTime;
    d.index_name = "time";
    d.index_unit = "s";
  }
  CheckNoCorruptCell(t, d, channels);
  const std::string detrend = t.Choice("detrend", {"none", "mean", "linear"}, "none");
  if (detrend != "none") {
    d = io::Detrend(d, channels, detrend == "mean" ? io::DetrendMode::kMean : io::DetrendMode::kLinear);
  }
  return spikes;
}

std::vector<ExperimentSpec> ReadExperiments(const JobTable& root) {
  std::vector<ExperimentSpec> out;
  std::vector<std::string> names;
  for (const JobTable& t : root.NonEmptyTableArray("experiment", "an identify job needs at least one [[experiment]]")) {
    ExperimentSpec e;
    e.name = ReadUniqueFileSafeName(t, "name", names);  // data_<name>.csv: two of one name overwrote each other
    e.role = t.Choice("role", {"estimation", "validation"}, "estimation");
    e.group = ReadFileSafeName(t, "group", "data");
    io::Dataset d = LoadDataset(t);
    // One channel each (input, output), or several (inputs = [...], outputs = [...]), not both.
    auto channels = [&](const char* one, const char* many, const std::string& fallback) {
      if (t.Has(one) && t.Has(many)) t.Fail(many, std::string("give ") + one + " or " + many + ", not both");
      std::vector<std::string> names = t.Has(many) ? t.Strings(many) : std::vector<std::string>{t.String(one, fallback)};
      if (names.empty() || names[0].empty()) t.Fail({}, "give input and output (channel names of the data)");
      for (const std::string& n : names) UseChannel(t, t.Has(many) ? many : one, n, d);
      // One column as two channels: a model of u1 and u1 has two inputs that cannot be told apart.
      if (const auto twice = FirstRepeat(names)) t.Fail(many, "'" + *twice + "' is listed twice: give each channel once");
      return names;
    };
    // Two channels: input then output. A generated prototype log has three (the torque reference,
    // the drive's command, the hook speed): the thesis's models are fitted from the reference.
    const bool generated = t.Has("generate");
    e.inputs = channels("input", "inputs", generated ? kPrototypeLogInput : d.channels.size() == 2 ? d.channels[0].name : "");
    e.outputs = channels("output", "outputs", generated ? kPrototypeLogOutput : d.channels.size() == 2 ? d.channels[1].name : "");
    for (const std::string& o : e.outputs) {
      if (std::find(e.inputs.begin(), e.inputs.end(), o) != e.inputs.end()) {
        t.Fail(t.Has("outputs") ? "outputs" : "output", "'" + o + "' is an input of this experiment too: a model of a "
                                                           "channel from itself is not identification");
      }
    }
    e.input = e.inputs[0];
    e.output = e.outputs[0];
    std::vector<std::string> used = e.inputs;
    used.insert(used.end(), e.outputs.begin(), e.outputs.end());
    e.spikes = PrepareDataset(t, d, used);
    if (d.rows() < 10) t.Fail({}, "fewer than 10 samples after preprocessing");
    // A constant output carries nothing to identify (and the fit percent, 1 − ‖y − ŷ‖/‖y − ȳ‖, is
    // undefined); the only input constant excites no dynamics (an OE fit of u = 1 "converged" at
    // −6 %). One of several inputs may be held in a record (a valve kept shut), so that is allowed.
    for (const auto& [channel_names, one, many] :
         {std::tuple{&e.inputs, "input", "inputs"}, std::tuple{&e.outputs, "output", "outputs"}}) {
      if (channel_names == &e.inputs && e.inputs.size() > 1) continue;
      for (const std::string& c : *channel_names) {
        const std::vector<double>& v = d.Find(c).values;
        if (!std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); })) continue;
        t.Fail(t.Has(many) ? many : one, "'" + c + "' is constant (" + derrick::FormatNumber(v.front(), 6) +
                                             ") over the record after preprocessing: nothing to identify");
      }
    }
    e.data = std::move(d);
    out.push_back(std::move(e));
  }
  return out;
}

std::string ExperimentHelp() {
  return "[[experiment]] name, role = \"estimation\" | \"validation\", group = \"data\" (every model is fitted on the\n"
         "  estimation experiments of each group and validated on that group's experiments)\n"
         "  generate = \"prototype_case1\" | \"prototype_case2\" (derrick's prototype model, 10.4.2; duration = 100,\n"
         "    log_interval = 0.02, load_mass = 100, seed = 1; channels motor_torque_reference, the default input,\n"
         "    motor_torque_command, the drive's command, and hook_speed, the default output), or file = \"...\"\n"
         "    (relative to the job file) with\n"
         "    format = \"auto\" | \"csv\" | \"las\" | \"witsml\" | \"mat\", log = \"name\" or log_number = 1.. (WITSML), index_column, sample_time (s),\n"
         "    sample_time_variable | sample_rate_variable (MAT: a 1x1 variable of the file that holds it, s or Hz),\n"
         "    header = [\"time [s]\", ...] (CSV without a header line: its columns, and its first line is data),\n"
         "    units = { column = \"unit\" } (every format: the unit of a column, LAS/WITSML curve or MAT variable,\n"
         "    replacing the file's; a column whose unit derrick does not know can be used only with one)\n"
         "  input, output (channel names), or inputs = [...], outputs = [...] (several: a MIMO model, type = \"nlss\");\n"
         "  segment = [from, to] (the index, SI: s, or m for a depth log; seconds from\n"
         "    the first row when the file has no index column but a sample time), rows = [first, last] (row numbers); nulls = \"fail\" | \"interpolate\" |\n"
         "  \"remove\"; resample = dt (s); detrend = \"none\" | \"mean\" | \"linear\"\n"
         "  [[experiment.spikes]] channel, below, above (the physical range, SI), threshold = 0 (Hampel, robust\n"
         "    standard deviations; 0 = off), window = 25, max_spread = 2000: spikes repaired on the whole record\n"
         "    before the segment, keeping the channel's integral (an encoder speed's angle)\n";
}

}  // namespace derrick::app
