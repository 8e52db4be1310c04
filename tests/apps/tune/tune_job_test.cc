// `derrick tune` end to end through RunTuneJob, on the shipped job files: requirement tuning on
// the prototype checked by an independent simulation, the tuned gains pasted into a simulate job,
// and the outputs a tune writes.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/support/quiet_run.h"
#include "apps/support/temp_dir.h"
#include "job/run_options.h"
#include "derrick/solvers/step_info.h"
#include "derrick/number_format.h"
#include "job/job_table.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"
#include "tune/tune_spec.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TempDir;

const fs::path kExamples = fs::path(DERRICK_SOURCE_DIR) / "examples";

std::vector<double> TunedValues(const nlohmann::json& summary) {
  std::vector<double> v;
  for (const auto& p : summary["gain_sets"][0]["parameters"]) v.push_back(p["final"].get<double>());
  return v;
}

TEST_CASE("Table 10.2 requirement tuning on the prototype meets its bounds, checked on a separate simulation",
          "[tune][requirements]") {
  TempDir tmp;
  const fs::path job_path = kExamples / "tune_prototype_requirements.toml";
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "out";
  nlohmann::json summary;
  CHECK(RunTuneJob(JobFile::Load(job_path), o, &summary) == kExitOk);

  // The check: read the job again, simulate its scenario with the tuned gains, and compute the step
  // figures from that response alone.
  const JobFile job = JobFile::Load(job_path);
  const TuneSpec spec = ReadTuneSpec(job.root());
  const std::vector<double> gains = TunedValues(summary);
  for (size_t i = 0; i < gains.size(); ++i) {
    CHECK(gains[i] >= spec.parameters[i].lower);
    CHECK(gains[i] <= spec.parameters[i].upper);
  }
  const TuningScenario& s = spec.scenarios.front();
  const TuningResponse r = SimulateTuningResponse(spec.setup, s, gains);
  const sim::Signal& reference = solvers::ChannelOf(s, solvers::ReferenceChannel(spec.setup.kind));
  const double target = reference(s.duration) - reference(0.0);
  const solvers::StepInfo info =
      solvers::ComputeStepInfo(r.t, r.measurement, target, spec.requirements.step_time, spec.requirements.band);
  // 10.4.3: rise time < 0.15 s, settling time < 0.3 s, overshoot < 1 %.
  CHECK(info.rise_time < 0.15);
  CHECK(info.settling_time < 0.3);
  CHECK(info.overshoot <= 0.01 + 1e-9);  // the envelope's edge: met with at most rounding to spare
  // The start did not meet them (the test would be empty otherwise).
  const TuningResponse r0 = SimulateTuningResponse(spec.setup, s, solvers::InitialValues(spec.parameters));
  CHECK(solvers::ComputeStepInfo(r0.t, r0.measurement, target, spec.requirements.step_time).overshoot > 0.1);
  CHECK(summary["requirements"]["met"].get<bool>());
}

TEST_CASE("tune --plots svg / none: summary.json and report.md name only the images written", "[tune][app]") {
  const PlotFormats formats = GENERATE(PlotFormats::kSvg, PlotFormats::kNone);
  INFO("--plots " << ToString(formats));
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "tune";
  o.plots = formats;
  nlohmann::json summary;
  const fs::path fixture = fs::path(DERRICK_SOURCE_DIR) / "tests/apps/cli/fixtures/tune_minimal.toml";
  REQUIRE(RunTuneJob(JobFile::Load(fixture), o, &summary) == kExitOk);
  std::vector<std::string> images;
  for (const auto& e : fs::directory_iterator(o.out_dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".png" || ext == ".svg") images.push_back(e.path().filename().string());
  }
  std::sort(images.begin(), images.end());
  const std::string report = ReadFile(o.out_dir / "report.md");
  if (formats == PlotFormats::kSvg) {
    CHECK(images == std::vector<std::string>{"cost.svg", "error_spin_up.svg", "error_zoom_spin_up.svg", "response_spin_up.svg"});
    CHECK(summary["plots"] == nlohmann::json({"response_spin_up.svg", "error_spin_up.svg", "error_zoom_spin_up.svg", "cost.svg"}));
    CHECK(report.find("](cost.svg)") != std::string::npos);
    CHECK(report.find(".png") == std::string::npos);
  } else {
    CHECK(images.empty());
    CHECK(summary["plots"].empty());
    CHECK(report.find("![") == std::string::npos);
  }
}

TEST_CASE("tune writes tuned.toml that a simulate job accepts as its controller", "[tune][app]") {
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "tune";
  nlohmann::json summary;
  const fs::path fixture = fs::path(DERRICK_SOURCE_DIR) / "tests/apps/cli/fixtures/tune_minimal.toml";
  REQUIRE(RunTuneJob(JobFile::Load(fixture), o, &summary) == kExitOk);
  for (const char* f : {"summary.json", "tuned.toml", "report.md", "responses_spin_up.csv", "response_spin_up.png",
                        "error_spin_up.png", "cost.png"}) {
    CHECK(fs::exists(o.out_dir / f));
  }
  // --plots png, the default: each figure once, and summary.json names exactly those.
  CHECK(summary["plots"] == nlohmann::json({"response_spin_up.png", "error_spin_up.png", "error_zoom_spin_up.png", "cost.png"}));
  CHECK_FALSE(fs::exists(o.out_dir / "cost.svg"));
  CHECK(summary["solver"]["final_cost"].get<double>() <= summary["solver"]["initial_cost"].get<double>());
  CHECK(summary["scenarios"][0]["after"]["ise_(rad/s)^2.s"].get<double>() <=
        summary["scenarios"][0]["before"]["ise_(rad/s)^2.s"].get<double>());
  CHECK(summary["cost_history"].size() == static_cast<size_t>(summary["solver"]["iterations"].get<int>() + 1));

  // Paste it under a simulate job's plant and scenario.
  const std::string tuned = ReadFile(o.out_dir / "tuned.toml");
  const std::string job = "name = \"pasted\"\n[rig]\npreset = \"field\"\npipes = 100\n"
                          "[plant]\ntype = \"torsional\"\nsections = 2\nideal_actuators = true\n"
                          "[simulation]\ndt = 1e-4\nduration = 0.3\nsample_time = 1e-3\n"
                          "[scenario]\nrotary_speed_reference = \"16 rpm\"\n" + tuned;
  RunOptions so;
  so.quiet = true;
  so.out_dir = tmp.path() / "simulate";
  nlohmann::json sim;
  CHECK(RunSimulateJob(JobFile::Parse(job, tmp.path() / "pasted.toml"), so, &sim) == kExitOk);
  CHECK(sim["cases"][0]["top_drive_controller"] == "PI");
}

TEST_CASE("tune over several scenarios: one figure of every scenario's ISE before and after, named on its axis",
          "[tune][app]") {
  TempDir tmp;
  const fs::path fixture = fs::path(DERRICK_SOURCE_DIR) / "tests/apps/cli/fixtures/tune_minimal.toml";
  const std::string text = ReadFile(fixture) +
                           "\n[[scenario]]\nname = \"spin_up_far\"\nduration = 0.3\n"
                           "reference = { type = \"ramp\", start = 0.02, slope = 400, initial = 0, end = 0.1, unit = \"rpm\" }\n";
  RunOptions o = testing::QuietInto(tmp.path() / "two");
  o.plots = PlotFormats::kPng;
  nlohmann::json summary;
  REQUIRE(RunTuneJob(JobFile::Parse(text, tmp.path() / "two.toml"), o, &summary) != kExitBadInput);
  const nlohmann::json& plots = summary["plots"];
  CHECK(std::find(plots.begin(), plots.end(), "ise_by_scenario.png") != plots.end());
  CHECK(fs::exists(o.out_dir / "ise_by_scenario.png"));
  CHECK(ReadFile(o.out_dir / "report.md").find("(ise_by_scenario.png)") != std::string::npos);
  // One scenario: the table and its response figures say it all, no overview.
  nlohmann::json one;
  RunOptions o1 = testing::QuietInto(tmp.path() / "one");
  o1.plots = PlotFormats::kPng;
  REQUIRE(RunTuneJob(JobFile::Load(fixture), o1, &one) != kExitBadInput);
  CHECK_FALSE(one["plots"].empty());
  CHECK(std::find(one["plots"].begin(), one["plots"].end(), "ise_by_scenario.png") == one["plots"].end());
}

TEST_CASE("tune with [solver] starts: every start reported, the lowest end is the result, before is the job's start",
          "[tune][app][starts]") {
  TempDir tmp;
  const fs::path fixture = fs::path(DERRICK_SOURCE_DIR) / "tests/apps/cli/fixtures/tune_minimal.toml";
  nlohmann::json single, multi;
  const RunOptions o1 = testing::QuietInto(tmp.path() / "single");
  REQUIRE(RunTuneJob(JobFile::Load(fixture), o1, &single) != kExitBadInput);
  const RunOptions o3 = testing::QuietInto(tmp.path() / "multi");
  const std::string text = ReadFile(fixture) + "\n[solver]\nstarts = 3\n";
  REQUIRE(RunTuneJob(JobFile::Parse(text, tmp.path() / "multi.toml"), o3, &multi) != kExitBadInput);
  const nlohmann::json& starts = multi["solver"]["starts"];
  REQUIRE(starts.size() == 3);
  CHECK(starts[0]["initial"] == nlohmann::json({2.0e4, 2.0e5}));
  // Start 0 is the single run's solve, and "before" stays the job's gains.
  CHECK(starts[0]["final_cost"].get<double>() == single["solver"]["final_cost"].get<double>());
  CHECK(multi["solver"]["initial_cost"].get<double>() == single["solver"]["initial_cost"].get<double>());
  CHECK(multi["scenarios"][0]["before"] == single["scenarios"][0]["before"]);
  // Spread starts: Halton points inside the bounds, not the job's gains.
  for (int k = 1; k < 3; ++k) {
    CHECK(starts[k]["initial"][0].get<double>() >= 1.0e3);
    CHECK(starts[k]["initial"][0].get<double>() <= 1.0e5);
    CHECK(starts[k]["initial"] != starts[0]["initial"]);
  }
  double lowest = INFINITY;
  int flagged = 0;
  for (const nlohmann::json& st : starts) {
    if (st.contains("final_cost")) lowest = std::min(lowest, st["final_cost"].get<double>());
    flagged += st["best"].get<bool>();
  }
  CHECK(flagged == 1);
  CHECK(multi["solver"]["final_cost"].get<double>() == lowest);
  CHECK(starts[multi["solver"]["best_start"].get<int>()]["final_cost"].get<double>() == lowest);
  CHECK(multi["solver"]["final_cost"].get<double>() <= single["solver"]["final_cost"].get<double>());
  CHECK(ReadFile(o3.out_dir / "report.md").find("## Starts") != std::string::npos);
}

TEST_CASE("tune: a requirements section without method = requirements is bad input", "[tune][errors]") {
  TempDir tmp;
  const fs::path fixture = fs::path(DERRICK_SOURCE_DIR) / "tests/apps/cli/fixtures/tune_minimal.toml";
  const std::string text = ReadFile(fixture) + "\n[requirements]\nrise_time = 0.1\n";
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "out";
  CHECK_THROWS_AS(RunTuneJob(JobFile::Parse(text, tmp.path() / "bad.toml"), o), InputError);
  CHECK_FALSE(fs::exists(o.out_dir));
}

TEST_CASE("tune: a gain written in [controller] is the start of its table row, the table keeping its bounds",
          "[tune][app]") {
  const std::string text = ReadFile(kExamples / "tune_vertical_cpid.toml");
  const TuneSpec table_only = ReadTuneSpec(JobFile::Parse(text, "job.toml").root());
  const auto row = [](const TuneSpec& s, const std::string& name) {
    return *std::find_if(s.parameters.begin(), s.parameters.end(), [&](const auto& p) { return p.name == name; });
  };
  const solvers::BoundedParameter po = row(table_only, "po");
  REQUIRE(po.lower < po.upper);
  const double start = po.lower + 0.25 * (po.upper - po.lower);  // inside Appendix B's bounds, not its initial
  REQUIRE(start != po.initial);
  const std::string with_gain = text + "\n";
  const size_t at = with_gain.find("preset = \"field_initial\"");
  REQUIRE(at != std::string::npos);
  const std::string job = with_gain.substr(0, at) + "po = " + FormatNumber(start, 17) + "\n" + with_gain.substr(at);
  const TuneSpec spec = ReadTuneSpec(JobFile::Parse(job, "job.toml").root());
  CHECK(row(spec, "po").initial == start);
  CHECK(row(spec, "po").lower == po.lower);
  CHECK(row(spec, "po").upper == po.upper);
  CHECK(row(spec, "po").scale == po.scale);
  CHECK(row(spec, "io").initial == row(table_only, "io").initial);  // not written: the table's start

  // Outside the table's bounds: refused at the controller's key.
  const std::string outside =
      with_gain.substr(0, at) + "po = " + FormatNumber(po.upper + 1.0, 17) + "\n" + with_gain.substr(at);
  try {
    ReadTuneSpec(JobFile::Parse(outside, "job.toml").root());
    FAIL("a start outside the bounds was accepted");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("[controller.po]") && Catch::Contains("outside its bounds"));
  }
}

}  // namespace
}  // namespace derrick::app
