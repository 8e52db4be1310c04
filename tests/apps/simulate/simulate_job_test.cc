#include "simulate/simulate_job.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"
#include "job/job_table.h"
#include "support/plot.h"
#include "skip.h"

// `derrick simulate` end to end through RunSimulateJob: the thesis 9.1.2 stick-slip job, and the
// bad job files of DESIGN.md §5 (InputError naming the key and the file:line, nothing written).

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::Matches;
using testing::Entries;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

// Replaces the first `from` of `text` by `to`; the test fails if `from` is absent (so an edit of
// the base job cannot turn a bad-input test into a test of something else).
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), to);
  return text;
}

// 1-based line of the first occurrence of `what` in `text`.
int LineOf(const std::string& text, const std::string& what) {
  const size_t at = text.find(what);
  REQUIRE(at != std::string::npos);
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  return line;
}

// "job.toml:<line>:" where <line> holds `what`.
std::string WhereOf(const std::string& text, const std::string& what) {
  return "job.toml:" + std::to_string(LineOf(text, what)) + ":";
}

// The smallest useful torsional job: 50 ms of the field rig at 6 rpm, a few hundred RK4 steps.
const std::string kMinimalJob = R"(name = "minimal"

[rig]
preset = "field"
pipes = 100
convention = "physical"

[plant]
type = "torsional"
sections = 2

[simulation]
dt = 1e-4
duration = 0.05
sample_time = 1e-3
log_interval = 1e-3

[scenario]
rotary_speed_reference = "6 rpm"
hook_speed = "3 ft/min"

[controller.top_drive]
type = "pi"
kp = 2.0e4
ki = 2.0e5
)";

// Appended to kMinimalJob by the plot and switch cases.
const std::string kPlotTable = R"(
[[output.plot]]
file = "speeds"
signals = ["bit_speed"]
unit = "rpm"
)";
const std::string kSwitchTable = R"(
[[scenario.switch]]
channel = "hook_speed"
watch = "bit_speed"
above = "3 rpm"
then = "1000 ft/min"
)";

RunOptions QuietTo(const fs::path& out) {
  RunOptions options;
  options.out_dir = out;
  options.quiet = true;
  return options;
}

// Writes `text` as <tmp>/job.toml and runs it into <tmp>/out. Returns the InputError's message
// ("" and a failed check if none was thrown), after checking that nothing was written: no out/,
// no staging directory, nothing but the job file in <tmp>.
std::string BadJobMessage(const std::string& text) {
  TempDir tmp;
  const fs::path job = tmp.path() / "job.toml";
  WriteFile(job, text);
  const fs::path out = tmp.path() / "out";
  std::string message;
  try {
    const int code = RunSimulateJob(JobFile::Load(job), QuietTo(out));
    FAIL_CHECK("no InputError; RunSimulateJob returned " << code);
  } catch (const InputError& e) {
    message = e.what();
  }
  INFO("message: " << message);
  CHECK_FALSE(fs::exists(out));
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"job.toml"});
  return message;
}

const nlohmann::json& FirstCase(const nlohmann::json& summary) {
  REQUIRE(summary.contains("cases"));
  REQUIRE(summary["cases"].is_array());
  REQUIRE_FALSE(summary["cases"].empty());
  return summary["cases"][0];
}

// ---------------------------------------------------------------------------------------------
// Thesis 9.1.2, the stick-slip behaviour test.

TEST_CASE("9.1.2 stick-slip: simulate examples/stick_slip_open_loop.toml sticks after the hook-speed jump "
          "and slips above 2.5x the 6 rpm reference",
          "[app][simulate]") {
  // The example job shortened from 30 s to 8 s: the jump happens at about 0.25 s and the first
  // stick at about 1.3 s, and 8 s hold three stick-slip cycles. Every other key, including dt and
  // the thresholds of the thesis, is the example's.
  TempDir tmp;
  const std::string example = ReadFile(fs::path(DERRICK_SOURCE_DIR) / "examples" / "stick_slip_open_loop.toml");
  REQUIRE_FALSE(example.empty());
  const fs::path job_path = tmp.path() / "stick_slip_open_loop.toml";
  WriteFile(job_path, Replace(example, "duration = 30.0", "duration = 8.0"));
  const fs::path out = tmp.path() / "out";

  nlohmann::json summary;
  REQUIRE(RunSimulateJob(JobFile::Load(job_path), QuietTo(out), &summary) == kExitOk);
  CHECK(summary["simulation"]["duration_s"].get<double>() == 8.0);
  const nlohmann::json& c = FirstCase(summary);

  // The hook-speed switch (3 -> 1000 ft/min when the bit reaches 3 rpm) happened.
  REQUIRE(c.contains("switch_times_s"));
  REQUIRE(c["switch_times_s"].size() == 1);
  REQUIRE(c["switch_times_s"][0].is_number());
  const double jump = c["switch_times_s"][0].get<double>();
  CHECK(std::isfinite(jump));
  CHECK(jump > 0.0);

  REQUIRE(c.contains("stick_slip"));
  const nlohmann::json& ss = c["stick_slip"];
  const double stick = ss["stick_time_s"].get<double>();
  const double transient = ss["stick_slip_transient_time_s"].get<double>();
  const double slip = ss["slip_time_s"].get<double>();
  const int events = ss["stick_events"].get<int>();
  const double ratio = ss["max_bit_speed_over_reference"].get<double>();
  WARN("9.1.2 phase durations, 8 s job, analysis window from 0.3 s: stick " << stick << " s, stick-slip transient "
       << transient << " s, slip " << slip << " s; " << events << " stick events, the first at "
       << ss["first_stick_s"].get<double>() << " s; hook-speed jump at " << jump << " s; max bit speed "
       << ss["max_bit_speed_rpm"].get<double>() << " rpm = " << ratio << " x the reference");

  // The bit enters the stick phase after the jump ...
  CHECK(events >= 1);
  CHECK(stick > 0.0);
  REQUIRE(ss["first_stick_s"].is_number());
  CHECK(ss["first_stick_s"].get<double>() > jump);
  // ... and then slips, faster than 2.5 x the reference (thesis 9.1.2).
  CHECK(slip > 0.0);
  CHECK(ss["reference_rpm"].get<double>() == Approx(6.0).epsilon(1e-12));
  CHECK(ratio > 2.5);
  // The phase times against the written trace, counted here over the analysis window (from 0.3 s);
  // in every stick sample the bit turns slower than the thesis's Dw = 0.1 rpm (9.1.2).
  {
    io::CsvOptions read;
    read.index_column = "time";
    const io::Dataset trace = io::ReadCsvDataset(out / "timeseries.csv", read);
    const std::vector<double>& phase = trace.Find("friction_phase").values;
    const std::vector<double>& wb = trace.Find("bit_speed").values;
    const double h = trace.index[1] - trace.index[0];
    double counted[3] = {0.0, 0.0, 0.0};
    double fastest_stuck = 0.0;
    for (size_t k = 0; k < trace.rows(); ++k) {
      if (trace.index[k] < 0.3 - 0.5 * h) continue;
      const int p = static_cast<int>(phase[k]);
      REQUIRE((p >= 0 && p <= 2));
      counted[p] += h;
      if (p == 0) fastest_stuck = std::max(fastest_stuck, std::abs(wb[k]));
    }
    CHECK(stick == Approx(counted[0]).margin(1.5 * h));
    CHECK(transient == Approx(counted[1]).margin(1.5 * h));
    CHECK(slip == Approx(counted[2]).margin(1.5 * h));
    CHECK(fastest_stuck < 0.1 * 2.0 * M_PI / 60.0);
  }

  // The outputs of DESIGN.md §6, committed as one folder.
  for (const char* f : {"summary.json", "report.md", "timeseries.csv"}) {
    INFO(f);
    CHECK(fs::is_regular_file(out / f));
  }
  const nlohmann::json on_disk = nlohmann::json::parse(ReadFile(out / "summary.json"));
  CHECK(on_disk["cases"][0]["stick_slip"]["stick_events"] == events);
  CHECK(on_disk["cases"][0]["switch_times_s"][0].get<double>() == Approx(jump).epsilon(1e-9));
  std::istringstream csv(ReadFile(out / "timeseries.csv"));
  std::string header;
  std::getline(csv, header);
  CHECK_THAT(header, Contains("time [s]"));
  CHECK_THAT(header, Contains("bit_speed [rad/s]"));
  int png = 0, svg = 0;
  for (const std::string& name : Entries(out)) {
    png += name.size() > 4 && name.substr(name.size() - 4) == ".png";
    svg += name.size() > 4 && name.substr(name.size() - 4) == ".svg";
    CHECK_THAT(name, !Contains(".partial-") && !Contains(".tmp-"));
  }
  CHECK(png >= 1);
  CHECK(svg == 0);  // --plots png, the default: each figure once, as PNG.
  CHECK(fs::is_regular_file(out / "speeds.png"));
  CHECK_THAT(ReadFile(out / "report.md"), Contains("(speeds.png)"));
  // Nothing but the job and the committed folder next to it.
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"out", "stick_slip_open_loop.toml"});
}

// ---------------------------------------------------------------------------------------------
// A valid job, so that the bad-input cases below fail for their own reason.

TEST_CASE("simulate: the minimal valid torsional job succeeds and writes its outputs", "[app][simulate]") {
  for (const std::string& text : {kMinimalJob, kMinimalJob + kPlotTable + kSwitchTable}) {
    TempDir tmp;
    WriteFile(tmp.path() / "job.toml", text);
    const fs::path out = tmp.path() / "out";
    nlohmann::json summary;
    REQUIRE(RunSimulateJob(JobFile::Load(tmp.path() / "job.toml"), QuietTo(out), &summary) == kExitOk);
    CHECK(summary["job_name"] == "minimal");
    CHECK(summary["plant"] == "torsional");
    CHECK(FirstCase(summary)["final_values"].contains("bit_speed [rad/s]"));
    CHECK(fs::is_regular_file(out / "summary.json"));
    CHECK(fs::is_regular_file(out / "report.md"));
    CHECK(fs::is_regular_file(out / "timeseries.csv"));
  }
}

TEST_CASE("simulate --plots: the images written are the ones summary.json and report.md name", "[app][simulate]") {
  const PlotFormats formats = GENERATE(PlotFormats::kPng, PlotFormats::kSvg, PlotFormats::kAll, PlotFormats::kNone);
  INFO("--plots " << ToString(formats));
  if (formats != PlotFormats::kNone && !IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  TempDir tmp;
  WriteFile(tmp.path() / "job.toml", kMinimalJob + kPlotTable);
  const fs::path out = tmp.path() / "out";
  RunOptions options = QuietTo(out);
  options.plots = formats;
  nlohmann::json summary;
  REQUIRE(RunSimulateJob(JobFile::Load(tmp.path() / "job.toml"), options, &summary) == kExitOk);

  std::vector<std::string> images;  // On disk.
  for (const std::string& name : Entries(out)) {
    const std::string ext = fs::path(name).extension().string();
    if (ext == ".png" || ext == ".svg") images.push_back(name);
  }
  std::vector<std::string> listed = summary["plots"].get<std::vector<std::string>>();
  std::sort(listed.begin(), listed.end());
  CHECK(listed == images);
  const std::string report = ReadFile(out / "report.md");
  switch (formats) {
    case PlotFormats::kPng:
      CHECK(images == std::vector<std::string>{"speeds.png"});
      CHECK_THAT(report, Contains("](speeds.png)"));
      break;
    case PlotFormats::kSvg:
      CHECK(images == std::vector<std::string>{"speeds.svg"});
      CHECK_THAT(report, Contains("](speeds.svg)"));
      break;
    case PlotFormats::kAll:
      CHECK(images == std::vector<std::string>{"speeds.png", "speeds.svg"});
      CHECK_THAT(report, Contains("](speeds.png)"));  // One link per figure.
      CHECK_THAT(report, !Contains("](speeds.svg)"));
      break;
    case PlotFormats::kNone:
      CHECK(images.empty());
      CHECK(summary["plots"].empty());
      CHECK_THAT(report, !Contains("!["));
      break;
  }
  // What the summary on disk says, too.
  CHECK(nlohmann::json::parse(ReadFile(out / "summary.json"))["plots"] == summary["plots"]);
}

// ---------------------------------------------------------------------------------------------
// Bad job files: InputError (exit 2) with the key and the file:line, and no output folder.

TEST_CASE("simulate: an unknown key (durration) is an InputError with its line and column", "[app][simulate]") {
  SECTION("an extra key") {
    const std::string text = Replace(kMinimalJob, "duration = 0.05\n", "duration = 0.05\ndurration = 1.0\n");
    const std::string message = BadJobMessage(text);
    CHECK_THAT(message, Contains(WhereOf(text, "durration")) && Contains("[simulation.durration] unknown key"));
  }
  SECTION("the key misspelt, so the required one is missing") {
    const std::string text = Replace(kMinimalJob, "duration = 0.05", "durration = 0.05");
    const std::string message = BadJobMessage(text);
    CHECK_THAT(message, Contains(WhereOf(text, "[simulation]") + "1: [simulation]"));
    CHECK_THAT(message, Contains("missing required key 'duration'"));
  }
}

TEST_CASE("simulate: a wrong type (dt = fast as a string) is an InputError naming simulation.dt", "[app][simulate]") {
  const std::string text = Replace(kMinimalJob, "dt = 1e-4", "dt = \"fast\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "dt = \"fast\"")));
  CHECK_THAT(message, Contains("[simulation.dt]") && Contains("expected a number"));
}

TEST_CASE("simulate: a negative mass (rig.override m_top = -5.0) is an InputError naming the key",
          "[app][simulate]") {
  const std::string text = Replace(kMinimalJob, "[plant]", "[rig.override]\nm_top = -5.0\n\n[plant]");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "m_top = -5.0")));
  CHECK_THAT(message, Contains("[rig.override.m_top]") && Contains("-5") && Contains("> 0"));
}

TEST_CASE("simulate: dt = 0 and dt < 0 are InputErrors naming dt and its line", "[app][simulate]") {
  const std::string dt = GENERATE(as<std::string>{}, "0", "0.0", "-1e-4");
  const std::string text = Replace(kMinimalJob, "dt = 1e-4", "dt = " + dt);
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "dt = " + dt)) && Contains("[simulation.dt]"));
  CHECK_THAT(message, Contains("> 0"));
}

TEST_CASE("simulate: a sample time or log interval that is not a multiple of dt is an InputError", "[app][simulate]") {
  SECTION("sample_time") {
    const std::string text = Replace(kMinimalJob, "sample_time = 1e-3", "sample_time = 1.5e-4");
    const std::string message = BadJobMessage(text);
    CHECK_THAT(message, Contains(WhereOf(text, "sample_time = 1.5e-4")) && Contains("[simulation.sample_time]"));
    CHECK_THAT(message, Contains("sample_time") && Contains("not an integer multiple of dt"));
  }
  SECTION("log_interval") {
    const std::string text = Replace(kMinimalJob, "log_interval = 1e-3", "log_interval = 2.5e-4");
    const std::string message = BadJobMessage(text);
    CHECK_THAT(message, Contains(WhereOf(text, "log_interval = 2.5e-4")) && Contains("[simulation.log_interval]"));
    CHECK_THAT(message, Contains("log_interval") && Contains("not an integer multiple of dt"));
  }
}

TEST_CASE("simulate: a missing job file is an InputError naming the file", "[app][simulate]") {
  TempDir tmp;
  const fs::path missing = tmp.path() / "no_such_job.toml";
  try {
    JobFile::Load(missing);
    FAIL_CHECK("JobFile::Load of a missing file did not throw");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Contains(missing.string() + ": cannot open the job file"));
  }
  CHECK(Entries(tmp.path()).empty());
}

TEST_CASE("simulate: malformed TOML is an InputError with its line and column", "[app][simulate]") {
  const std::string text = Replace(kMinimalJob, "pipes = 100", "pipes = = 100");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "pipes = = 100") + "9: not valid TOML"));
}

TEST_CASE("simulate: an unknown unit (6 rpn) is an InputError naming the key", "[app][simulate]") {
  const std::string text = Replace(kMinimalJob, "\"6 rpm\"", "\"6 rpn\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "6 rpn") + "26: [scenario.rotary_speed_reference]"));
  CHECK_THAT(message, Contains("unknown unit 'rpn'") && Contains("rad/s"));
}

TEST_CASE("simulate: a unit of the wrong dimension (rotary_speed_reference = 6 m) is an InputError naming the key",
          "[app][simulate]") {
  const std::string text = Replace(kMinimalJob, "\"6 rpm\"", "\"6 m\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "\"6 m\"") + "26: [scenario.rotary_speed_reference]"));
  CHECK_THAT(message, Contains("'m'") && Contains("expected a unit of rad/s"));
}

// The four cases below check only that the message starts with "job.toml:<line>:<column>:
// [<table>[0]" and names the bad value, so that the key's line and the table's line both pass.

TEST_CASE("simulate: a plot naming an unknown signal is an InputError naming output.plot and its line",
          "[app][simulate]") {
  const std::string text = Replace(kMinimalJob + kPlotTable, "[\"bit_speed\"]", "[\"bit_sped\"]");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains("bit_sped"));
  CHECK_THAT(message, Matches(".*job\\.toml:[0-9]+:[0-9]+: \\[output\\.plot\\[0\\].*"));
}

TEST_CASE("simulate: a plot in an unknown unit or a unit of the wrong dimension is an InputError naming "
          "output.plot and its line",
          "[app][simulate]") {
  const std::string unit = GENERATE(as<std::string>{}, "rpn", "m");
  const std::string text = Replace(kMinimalJob + kPlotTable, "unit = \"rpm\"", "unit = \"" + unit + "\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains("'" + unit + "'"));
  CHECK_THAT(message, Matches(".*job\\.toml:[0-9]+:[0-9]+: \\[output\\.plot\\[0\\].*"));
}

TEST_CASE("simulate: a switch watching an unknown signal is an InputError naming scenario.switch and its line",
          "[app][simulate]") {
  const std::string text = Replace(kMinimalJob + kSwitchTable, "watch = \"bit_speed\"", "watch = \"bit_sped\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains("bit_sped"));
  CHECK_THAT(message, Matches(".*job\\.toml:[0-9]+:[0-9]+: \\[scenario\\.switch\\[0\\].*"));
}

TEST_CASE("simulate: a switch threshold in an unknown unit or a unit of the wrong dimension is an InputError "
          "naming scenario.switch and its line",
          "[app][simulate]") {
  // The threshold is in the unit of the watched signal (bit_speed, rad/s): "3 m" must not pass as 3 rad/s.
  const std::string unit = GENERATE(as<std::string>{}, "rpn", "m");
  const std::string text = Replace(kMinimalJob + kSwitchTable, "above = \"3 rpm\"", "above = \"3 " + unit + "\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains("'" + unit + "'"));
  CHECK_THAT(message, Matches(".*job\\.toml:[0-9]+:[0-9]+: \\[scenario\\.switch\\[0\\].*"));
}

TEST_CASE("simulate: a switch on a channel not set in the scenario is an InputError naming the key", "[app][simulate]") {
  const std::string text = Replace(kMinimalJob + kSwitchTable, "channel = \"hook_speed\"", "channel = \"hook_sped\"");
  const std::string message = BadJobMessage(text);
  CHECK_THAT(message, Contains(WhereOf(text, "hook_sped") + "11: [scenario.switch[0].channel]"));
}

}  // namespace
}  // namespace derrick::app
