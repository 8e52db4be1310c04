// The seam between `derrick tune` and `derrick simulate` (issue 14, must show): the tuned.toml of
// a tune, pasted into a simulate job of the same scenario, reproduces tune's final ISE to 1e-12
// relative. Both jobs build the controller through lib/loop's one factory; this checks that the
// two closed loops around it (tune's residual loop and simulate's case loop) are the same loop:
// the same plant, initial state, feedforward, reference rate, measured torque and sampling.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/support/quiet_run.h"
#include "apps/support/temp_dir.h"
#include "job/run_options.h"
#include "job/job_table.h"
#include "job/simulate_spec.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TempDir;

// The field rig of the tune examples (100 pipes, the fast actuator their gains need), as a job's
// [rig] with `pipes` pipes.
std::string FieldRig(double pipes = 100) {
  return "[rig]\npreset = \"field\"\npipes = " + std::to_string(pipes) + "\n[rig.override]\nactuator_wn = 1.0e4\n";
}

// A [simulation] of the tune examples' clock: plant step 1e-5 s, controller at 1e-4 s.
std::string Clock(double duration) {
  return "[simulation]\ndt = 1e-5\nduration = " + std::to_string(duration) + "\nsample_time = 1e-4\n";
}

// Quiet, no plots: the seam is in the numbers.
using testing::QuietInto;

struct Seam {
  double start_ise;     // summary.scenarios[0].before ISE
  double tune_ise;      // summary.scenarios[0].after ISE
  double tune_cost;     // the solver's final Σr², the same quantity as the residuals see it
  double simulate_ise;  // the pasted controller's ISE in simulate
};

// Runs the tune example, then simulate with `simulate_job` + the tuned.toml it wrote.
// `overrides` go to the tune job (--set).
Seam RunSeam(const std::string& example, const std::string& simulate_job, const std::string& loop_key,
             const std::string& tune_ise_key, const std::vector<std::string>& overrides = {}) {
  TempDir tmp;
  const RunOptions o = QuietInto(tmp.path() / "tune");
  nlohmann::json tuned_summary;
  JobFile tune_job = JobFile::Load(fs::path(DERRICK_SOURCE_DIR) / "examples" / example);
  for (const std::string& assignment : overrides) tune_job.Override(assignment);
  // Exit 1 (stopped short of the optimality tolerance) still writes the best gains: the seam holds for them too.
  const int tune_exit = RunTuneJob(tune_job, o, &tuned_summary);
  REQUIRE((tune_exit == kExitOk || tune_exit == kExitJobFailed));
  const std::string job = simulate_job + ReadFile(o.out_dir / "tuned.toml");
  const RunOptions so = QuietInto(tmp.path() / "simulate");
  nlohmann::json sim;
  REQUIRE(RunSimulateJob(JobFile::Parse(job, tmp.path() / "pasted.toml"), so, &sim) == kExitOk);
  return {tuned_summary["scenarios"][0]["before"][tune_ise_key].get<double>(),
          tuned_summary["scenarios"][0]["after"][tune_ise_key].get<double>(),
          tuned_summary["solver"]["final_cost"].get<double>(), sim["cases"][0][loop_key]["ise"].get<double>()};
}

TEST_CASE("tuned.toml of the vertical CPID tune, pasted into simulate, reproduces its ISE to 1e-12",
          "[tune][simulate][contract]") {
  // examples/tune_vertical_cpid.toml (the demo) restated as a simulate job.
  const std::string job = "name = \"pasted_vertical\"\n" + FieldRig() + Clock(2.0) + R"([plant]
type = "hoist"
initial_hook_position = "-50 ft"
[scenario]
hook_speed_reference = { type = "table", time = [0.0, 0.1, 0.3, 1.2, 1.4], value = [0, 0, -40.5, -40.5, 0], unit = "ft/min" }
vertical_disturbance = { type = "sine", amplitude = 2.0e4, frequency = 1.0 }
)";
  const Seam s = RunSeam("tune_vertical_cpid.toml", job, "hoist_loop", "ise_(m/s)^2.s");
  INFO("tune " << s.tune_ise << ", solver " << s.tune_cost << ", simulate " << s.simulate_ise);
  CHECK(s.simulate_ise == Approx(s.tune_ise).epsilon(1e-12).margin(0));
  CHECK(s.tune_cost == Approx(s.tune_ise).epsilon(1e-12).margin(0));
}

TEST_CASE("tuned.toml of the rotational CPID tune, pasted into simulate, reproduces its ISE to 1e-12",
          "[tune][simulate][contract]") {
  // examples/tune_rotational_cpid.toml: the top drive off bottom on the 2-lump string.
  const std::string job = "name = \"pasted_rotational\"\n" + FieldRig() + Clock(2.0) + R"([plant]
type = "torsional"
sections = 2
[scenario]
rotary_speed_reference = { type = "table", time = [0.0, 0.1, 0.4], value = [0, 0, 120], unit = "rpm" }
rotational_disturbance = { type = "sine", amplitude = 5.0e3, frequency = 2.0 }
on_bottom = 0
)";
  // Three of the example's 15 iterations: the seam is about the gains written, whichever they are,
  // and these are already far from the start (a sanitizer build runs the whole tune for minutes).
  const Seam s = RunSeam("tune_rotational_cpid.toml", job, "rotary_loop", "ise_(rad/s)^2.s", {"tune.max_iterations=3"});
  CHECK(s.tune_ise < 0.8 * s.start_ise);
  INFO("tune " << s.tune_ise << ", solver " << s.tune_cost << ", simulate " << s.simulate_ise);
  CHECK(s.simulate_ise == Approx(s.tune_ise).epsilon(1e-12).margin(0));
}

TEST_CASE("the tuned.toml of a scheduled tune is one gain schedule that simulate runs at its rig's pipe count",
          "[tune][simulate][contract][schedule]") {
  // A small schedule (three operating points, two iterations): what matters is the seam, not the optimum.
  const std::string tune_job = "name = \"scheduled_seam\"\n" + FieldRig() + R"([tune]
loop = "vertical"
table = "appendix_b"
max_iterations = 2
dt = 1e-5
sample_time = 1e-4
[controller]
type = "cpid"
preset = "field_initial"
[[scenario]]
name = "trip"
duration = 0.2
initial_hook_position = "-50 ft"
reference = { type = "table", time = [0.0, 0.05, 0.15], value = [0, 0, -40.5], unit = "ft/min" }
disturbance = { type = "sine", amplitude = 2.0e4, frequency = 1.0 }
[schedule]
pipes = [50, 100, 150]
smoothness = 1e-12
)";
  TempDir tmp;
  const RunOptions o = QuietInto(tmp.path() / "tune");
  nlohmann::json tuned;
  const int tune_exit = RunTuneJob(JobFile::Parse(tune_job, tmp.path() / "scheduled.toml"), o, &tuned);
  REQUIRE((tune_exit == kExitOk || tune_exit == kExitJobFailed));
  const std::string pasted = ReadFile(o.out_dir / "tuned.toml");
  // Valid TOML with one [controller.drawworks] (it held one table per operating point before).
  CHECK(pasted.find("[controller.drawworks]") == pasted.rfind("[controller.drawworks]"));
  CHECK(pasted.find("[controller.drawworks.schedule]") != std::string::npos);

  auto job_at = [&](double pipes) {
    return JobFile::Parse("name = \"scheduled_at\"\n" + FieldRig(pipes) + Clock(0.2) + R"([plant]
type = "hoist"
initial_hook_position = "-50 ft"
[scenario]
hook_speed_reference = { type = "table", time = [0.0, 0.05, 0.15], value = [0, 0, -40.5], unit = "ft/min" }
vertical_disturbance = { type = "sine", amplitude = 2.0e4, frequency = 1.0 }
)" + pasted,
                          tmp.path() / "pasted.toml");
  };
  auto simulate_at = [&](double pipes, nlohmann::json* summary) {
    return RunSimulateJob(job_at(pipes), QuietInto(tmp.path() / ("simulate_" + std::to_string(static_cast<int>(pipes)))),
                          summary);
  };
  const std::vector<double> points = {50, 100, 150};
  for (size_t g = 0; g < points.size(); ++g) {
    nlohmann::json sim;
    REQUIRE(simulate_at(points[g], &sim) == kExitOk);
    const double tune_ise = tuned["scenarios"][g]["after"]["ise_(m/s)^2.s"].get<double>();
    INFO("operating point " << points[g] << " pipes: tune " << tune_ise);
    CHECK(tuned["scenarios"][g]["pipes"].get<double>() == points[g]);
    CHECK(sim["cases"][0]["hoist_loop"]["ise"].get<double>() == Approx(tune_ise).epsilon(1e-12).margin(0));
  }
  // The same schedule read from the tune's output by [controller] from = ..., without pasting.
  {
    const std::string job = "name = \"scheduled_from\"\n" + FieldRig(100) + Clock(0.2) + R"([plant]
type = "hoist"
initial_hook_position = "-50 ft"
[scenario]
hook_speed_reference = { type = "table", time = [0.0, 0.05, 0.15], value = [0, 0, -40.5], unit = "ft/min" }
vertical_disturbance = { type = "sine", amplitude = 2.0e4, frequency = 1.0 }
[controller]
from = ")" + (o.out_dir / "tuned.toml").string() + "\"\n";
    nlohmann::json sim;
    REQUIRE(RunSimulateJob(JobFile::Parse(job, tmp.path() / "from.toml"), QuietInto(tmp.path() / "simulate_from"), &sim) ==
            kExitOk);
    CHECK(sim["cases"][0]["hoist_loop"]["ise"].get<double>() ==
          Approx(tuned["scenarios"][1]["after"]["ise_(m/s)^2.s"].get<double>()).epsilon(1e-12).margin(0));
  }
  // Between the points the gains are interpolated linearly (75 pipes: halfway from 50 to 100);
  // outside them the schedule says where it ends.
  const SimulateSpec between = ReadSimulateSpec(job_at(75).root());
  REQUIRE(between.drawworks.size() == 1);
  int differing = 0;  // gains that differ between the two points, which the check needs to mean anything
  for (const auto& p : tuned["gain_sets"][0]["parameters"]) {
    const std::string key = p["name"].get<std::string>();
    const double at50 = p["final"].get<double>();
    double at100 = 0;
    for (const auto& q : tuned["gain_sets"][1]["parameters"]) {
      if (q["name"] == key) at100 = q["final"].get<double>();
    }
    INFO(key);
    CHECK(between.drawworks[0].numbers.at(key) == Approx(0.5 * (at50 + at100)).epsilon(1e-15));
    differing += at50 != at100;
  }
  CHECK(differing > 0);
  nlohmann::json halfway;
  CHECK(simulate_at(75, &halfway) == kExitOk);
  CHECK_THROWS_WITH(simulate_at(200, nullptr), Catch::Contains("outside the schedule's range [50, 150]"));
}

}  // namespace
}  // namespace derrick::app
