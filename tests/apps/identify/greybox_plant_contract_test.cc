// The seam between a grey-box fit and the jobs that use the rig: the rig_override.toml that
// `derrick identify` writes for the hoist grey-box model, pasted into a simulate job that replays
// the experiment's logged motor command, reproduces the fit's own free run (ideal actuators on
// both sides, so that the comparison does not hinge on the actuator's initial torque).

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

}  // namespace
}  // namespace derrick::app
