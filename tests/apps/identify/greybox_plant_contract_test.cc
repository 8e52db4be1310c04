// The seam between a grey-box fit and the jobs that use it: the rig_override.toml that
// `derrick identify` writes for the hoist grey-box model, pasted into a simulate job that replays
// the experiment's logged motor command, reproduces the fit's own free run (ideal actuators on
// both sides, so that the comparison does not hinge on the actuator's initial torque); and every
// grey-box entry of models.json (the torsional rig's laws, a model written in the job), run by
// `derrick simulate` as the plant on the inputs the fit saw, reproduces the fit's free run.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "derrick/io/csv_dataset.h"
#include "identify/identify_job.h"
#include "job/job_table.h"
#include "job/run_options.h"
#include "simulate/greybox_plant_job.h"
#include "simulate/simulate_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_CASE("the hoist grey-box fit's rig_override.toml, in a simulate job, reproduces the fit's free run",
          "[identify][greybox][app]") {
  TempDir tmp;
  const std::string identify = R"(name = "gb_hoist"
[greybox]
model = "hoist"
rig = "prototype"
pipes = 0
ideal_actuator = true
substeps = 20
max_iterations = 50
inputs = { motor_command = "motor_torque_reference" }
outputs = { hook_speed = "hook_speed" }
initial_state = { drawworks_torque = 0.0, drawworks_torque_rate = 0.0, hook_position = -0.9144, hook_speed = "data" }
[greybox.parameters]
m_top = { initial = 70.0, lower = 1.0, upper = 1000.0 }
mud_friction = { initial = 10.0, lower = 0.0, upper = 1000.0, scale = 10.0 }
[[experiment]]
name = "est"
generate = "prototype_case2"
duration = 20.0
)";
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = tmp.path() / "id";
  REQUIRE(RunIdentifyJob(JobFile::Parse(identify, tmp.path() / "id.toml"), o) == kExitOk);
  const std::string rig = Read(o.out_dir / "rig_override.toml");
  REQUIRE(rig.find("[rig.override]") != std::string::npos);

  // The fit's free run and the input it saw, at 50 Hz.
  io::CsvOptions csv;
  csv.index_column = "time";
  const io::Dataset fit = io::ReadCsvDataset(o.out_dir / "greybox_est.csv", csv);
  const std::vector<double>& speed = fit.Find("simulated_hook_speed_hoist").values;

  // The same experiment in simulate: the fitted rig, the logged command replayed open loop, RK4 at
  // the fit's step (1 ms), from rest at the fit's position.
  const std::string simulate = rig + R"(
[plant]
type = "hoist"
ideal_actuators = true
initial_hook_position = -0.9144
[simulation]
dt = 1e-3
duration = 19.98
log_interval = 0.02
[scenario]
drawworks_torque = { type = "csv", file = ")" + (o.out_dir / "greybox_est.csv").string() +
                             R"(", time_column = "time", value_column = "input_motor_command" }
)";
  RunOptions so = o;
  so.out_dir = tmp.path() / "sim";
  REQUIRE(RunSimulateJob(JobFile::Parse("name = \"replay\"\n" + simulate, tmp.path() / "sim.toml"), so) == kExitOk);
  const io::Dataset sim = io::ReadCsvDataset(so.out_dir / "timeseries.csv", csv);
  const std::vector<double>& replay = sim.Find("hook_speed").values;
  REQUIRE(replay.size() == speed.size());
  double worst = 0, range = 0;
  for (size_t k = 0; k < speed.size(); ++k) {
    worst = std::max(worst, std::abs(replay[k] - speed[k]));
    range = std::max(range, std::abs(speed[k]));
  }
  INFO("largest difference " << worst << " m/s over a speed range of " << range << " m/s");
  // With ideal actuators (the motor torque is the command, so no actuator state to start), the
  // two runs differ only in how the command is held inside a 1-ms step (simulate: constant, the
  // fit: linear between samples) and in the command's 7 printed digits.
  CHECK(worst <= 5e-4 * range);  // measured 1.4e-4
}

// Fits `identify` (one estimation experiment, fitted whole, so that models.json's initial state is
// the fit's own), then simulates the entry `model` on the inputs the fit saw (replayed from
// greybox_est.csv) and returns the largest difference from the fit's free run of `output`,
// relative to its range.
double ReplayDifference(const std::string& identify, const std::string& model, const std::vector<std::string>& inputs,
                        const std::string& output, const std::string& law_label) {
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = tmp.path() / "id";
  REQUIRE(RunIdentifyJob(JobFile::Parse(identify, fs::path(DERRICK_SOURCE_DIR) / "tests/job_corpus/id.toml"), o) ==
          kExitOk);
  io::CsvOptions csv;
  csv.index_column = "time";
  const fs::path est = o.out_dir / "greybox_est.csv";
  const io::Dataset fit = io::ReadCsvDataset(est, csv);
  const std::vector<double>& free_run = fit.Find("simulated_" + output + "_" + law_label).values;
  std::string simulate = "name = \"replay\"\n[plant]\ntype = \"identified\"\nmodel_file = \"" +
                         (o.out_dir / "models.json").string() + "\"\nmodel = \"" + model + "\"\n" +
                         "[simulation]\nduration = " + std::to_string(fit.index.back()) + "\n[scenario.inputs]\n";
  for (const std::string& in : inputs) {
    simulate += in + " = { type = \"csv\", file = \"" + est.string() + "\", time_column = \"time\", value_column = \"input_" +
                in + "\" }\n";
  }
  RunOptions so = o;
  so.out_dir = tmp.path() / "sim";
  nlohmann::json summary;
  REQUIRE(RunSimulateJob(JobFile::Parse(simulate, tmp.path() / "sim.toml"), so, &summary) == kExitOk);
  CHECK(summary["plant"]["kind"] == "greybox");
  const io::Dataset sim = io::ReadCsvDataset(so.out_dir / "timeseries.csv", csv);
  const std::vector<double>& replay = sim.Find(output).values;
  REQUIRE(replay.size() == free_run.size());
  double worst = 0, range = 0;
  for (size_t k = 0; k < free_run.size(); ++k) {
    worst = std::max(worst, std::abs(replay[k] - free_run[k]));
    range = std::max(range, std::abs(free_run[k]));
  }
  REQUIRE(range > 0);
  return worst / range;
}

TEST_CASE("a torsional rig entry of models.json, simulated on the fit's inputs, reproduces the fit's free run",
          "[identify][greybox][simulate][app]") {
  const std::string identify = R"(name = "gb_rig"
[greybox]
laws = ["karnopp"]
scalings = ["wob"]
substeps = 2
max_iterations = 10
inputs = { top_speed = "top_speed", wob = "wob" }
outputs = { bit_speed = "bit_speed", bit_torque = "tob" }
initial_state = { twist = "fit", bit_speed = "data" }
initial_state_bounds = { twist = { initial = 2.0, lower = -10.0, upper = 10.0 } }
[greybox.parameters]
inertia = { initial = 0.003, lower = 1e-4, upper = 0.1 }
stiffness = { initial = 1.0, lower = 0.1, upper = 10.0 }
damping = 0.001
stick_band = 0.05
static_excess_per_wob = { initial = 0.003, lower = 0.0, upper = 0.02 }
coulomb_per_wob = { initial = 0.002, lower = 0.0, upper = 0.02 }
decay = { initial = 0.3, lower = 0.0, upper = 5.0 }
viscous = 0.001
[[experiment]]
name = "est"
file = "data/greybox_rig.csv"
index_column = "time"
)";
  const double d = ReplayDifference(identify, "torsional_rig/karnopp*wob", {"top_speed", "wob"}, "bit_speed", "karnopp*wob");
  // The same model, parameters, initial state and RK4 steps; the inputs differ only in the CSV's
  // 10 printed digits.
  CHECK(d <= 1e-7);  // measured 0: the fixture's 7 digits survive the CSV's 10
}

TEST_CASE("an expression model entry of models.json, simulated on the fit's inputs, reproduces the fit's free run",
          "[identify][greybox][expression][simulate][app]") {
  const std::string identify = R"toml(name = "gb_tanks"
[greybox]
model = "expression"
substeps = 2
max_iterations = 10
inputs = { u = "u" }
outputs = { y = "y" }
initial_state = { h1 = "fit", h2 = "fit" }
initial_state_bounds = { h1 = { initial = 3.0, lower = 0.0, upper = 12.0 }, h2 = { initial = 3.0, lower = 0.0, upper = 12.0 } }
units = { h1 = "V", h2 = "V", u = "V", y = "V" }
[greybox.definitions]
q1 = "k1*sqrt(max(h1, 0.001))"
[greybox.equations]
h1 = "k4*u - q1"
h2 = "k2*sqrt(max(h1, 0.001)) - k3*sqrt(max(h2, 0.001))"
[greybox.output_equations]
y = "h2"
[greybox.parameters]
k1 = { initial = 0.04, lower = 1e-4, upper = 1.0 }
k2 = { initial = 0.04, lower = 1e-4, upper = 1.0 }
k3 = { initial = 0.04, lower = 1e-4, upper = 1.0 }
k4 = { initial = 0.04, lower = 1e-4, upper = 1.0 }
[[experiment]]
name = "est"
file = "data/greybox_tanks.csv"
index_column = "time"
)toml";
  const double d = ReplayDifference(identify, "expression", {"u"}, "y", "expression");
  CHECK(d <= 1e-7);  // measured 0
}

TEST_CASE("simulate rejects a grey-box entry it cannot rebuild, and an input the model does not have",
          "[identify][greybox][simulate][app]") {
  TempDir tmp;
  const fs::path models = tmp.path() / "models.json";
  nlohmann::json entry = {{"name", "m"},
                          {"type", "greybox"},
                          {"source", {{"model", "torsional_rig"}, {"law", "stribeck"}, {"scaling", "constant"},
                                      {"stick", "switch"}, {"elements", 1}}},
                          {"sample_time_s", 0.001},
                          {"parameters", nlohmann::json::array()}};
  std::ofstream(models) << nlohmann::json{{"derrick_models", {entry}}}.dump();
  const std::string job = "name = \"m\"\n[plant]\ntype = \"identified\"\nmodel_file = \"" + models.string() +
                          "\"\nmodel = \"m\"\n[simulation]\nduration = 1.0\n";
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = tmp.path() / "out";
  REQUIRE(IsGreyBoxPlantJob(JobFile::Parse(job, tmp.path() / "j.toml")));
  CHECK_THROWS_WITH(RunSimulateJob(JobFile::Parse(job, tmp.path() / "j.toml"), o),
                    Catch::Contains("model 'm'") && Catch::Contains("parameters must list the model's"));
  CHECK_FALSE(fs::exists(o.out_dir));

  entry["source"]["law"] = "sticky";
  std::ofstream(models) << nlohmann::json{{"derrick_models", {entry}}}.dump();
  CHECK_THROWS_WITH(RunSimulateJob(JobFile::Parse(job, tmp.path() / "j.toml"), o), Catch::Contains("unknown bit law"));
}

}  // namespace
}  // namespace derrick::app
