// The seam between `derrick tune` and `derrick simulate` (issue 14, must show): the tuned.toml of
// a tune, pasted into a simulate job of the same scenario, reproduces tune's final ISE to 1e-12
// relative. Both jobs build the controller through lib/loop's one factory; this checks that the
// two closed loops around it (tune's residual loop and simulate's case loop) are the same loop:
// the same plant, initial state, feedforward, reference rate, measured torque and sampling.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "cli/run_options.h"
#include "job/job_table.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TempDir;

struct Seam {
  double tune_ise;      // summary.scenarios[0].after ISE
  double tune_cost;     // the solver's final Σr², the same quantity as the residuals see it
  double simulate_ise;  // the pasted controller's ISE in simulate
};

// Runs the tune example, then simulate with `simulate_job` + the tuned.toml it wrote.
Seam RunSeam(const std::string& example, const std::string& simulate_job, const std::string& loop_key,
             const std::string& tune_ise_key) {
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = tmp.path() / "tune";
  nlohmann::json tuned_summary;
  // Exit 1 (stopped short of the optimality tolerance) still writes the best gains: the seam holds for them too.
  const int tune_exit = RunTuneJob(JobFile::Load(fs::path(DERRICK_SOURCE_DIR) / "examples" / example), o, &tuned_summary);
  REQUIRE((tune_exit == kExitOk || tune_exit == kExitJobFailed));
  const std::string job = simulate_job + ReadFile(o.out_dir / "tuned.toml");
  RunOptions so = o;
  so.out_dir = tmp.path() / "simulate";
  nlohmann::json sim;
  REQUIRE(RunSimulateJob(JobFile::Parse(job, tmp.path() / "pasted.toml"), so, &sim) == kExitOk);
  return {tuned_summary["scenarios"][0]["after"][tune_ise_key].get<double>(),
          tuned_summary["solver"]["final_cost"].get<double>(), sim["cases"][0][loop_key]["ise"].get<double>()};
}

TEST_CASE("tuned.toml of the vertical CPID tune, pasted into simulate, reproduces its ISE to 1e-12",
          "[tune][simulate][contract]") {
  // examples/tune_vertical_cpid.toml (the demo) restated as a simulate job.
  const std::string job = R"(name = "pasted_vertical"
[rig]
preset = "field"
pipes = 100
[rig.override]
actuator_wn = 1.0e4
[plant]
type = "hoist"
initial_hook_position = "-50 ft"
[simulation]
dt = 1e-5
duration = 2.0
sample_time = 1e-4
log_interval = 1e-3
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
  const std::string job = R"(name = "pasted_rotational"
[rig]
preset = "field"
pipes = 100
[rig.override]
actuator_wn = 1.0e4
[plant]
type = "torsional"
sections = 2
[simulation]
dt = 1e-5
duration = 2.0
sample_time = 1e-4
log_interval = 1e-3
[scenario]
rotary_speed_reference = { type = "table", time = [0.0, 0.1, 0.4], value = [0, 0, 120], unit = "rpm" }
rotational_disturbance = { type = "sine", amplitude = 5.0e3, frequency = 2.0 }
on_bottom = 0
)";
  const Seam s = RunSeam("tune_rotational_cpid.toml", job, "rotary_loop", "ise_(rad/s)^2.s");
  INFO("tune " << s.tune_ise << ", solver " << s.tune_cost << ", simulate " << s.simulate_ise);
  CHECK(s.simulate_ise == Approx(s.tune_ise).epsilon(1e-12).margin(0));
}

}  // namespace
}  // namespace derrick::app
