// `derrick identify` end to end: a transfer function fitted to a generated prototype log, written
// to models.json, and loaded as the design plant of a loop-shaping controller in a simulate job.

#include <algorithm>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "cli/run_options.h"
#include "derrick/input_error.h"
#include "identify/identify_job.h"
#include "job/job_table.h"
#include "simulate/controller_spec.h"
#include "simulate/simulate_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

TEST_CASE("identify fits an OE model to the case-1 prototype log, and LSC loads it from models.json",
          "[identify][app]") {
  TempDir tmp;
  const std::string job = R"(name = "id_lsc"
[identify]
init_samples = 20
starts = 1
continuous = "tustin"
[[experiment]]
name = "est"
generate = "prototype_case1"
duration = 20.0
detrend = "mean"
[[model]]
name = "oe22"
type = "oe"
nb = 2
nf = 2
nk = 1
)";
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "id";
  nlohmann::json summary;
  REQUIRE(RunIdentifyJob(JobFile::Parse(job, tmp.path() / "id.toml"), o, &summary) == kExitOk);
  const nlohmann::json& m = summary["models"][0];
  // The closed-loop prototype is nearly linear at this amplitude: the OE model must track it well
  // (measured 93.6 % on this log; 85 % leaves room for other seeds, not for a broken fit).
  CHECK(m["experiments"][0]["fit_percent"].get<double>() > 85.0);
  CHECK(summary["experiments"][0]["source"].get<std::string>().rfind("simulated:", 0) == 0);

  const fs::path models = o.out_dir / "models.json";
  const lti::TransferFunction g = ContinuousModelFromFile(models.string(), "oe22");
  CHECK(g.denominator().size() == 3);
  CHECK_THROWS_AS(ContinuousModelFromFile(models.string(), "no_such_model"), InputError);

  const std::string sim = "name = \"lsc_on_identified\"\n[rig]\npreset = \"prototype\"\npipes = 0\n"
                          "[plant]\ntype = \"hoist\"\nideal_actuators = true\n"
                          "[simulation]\ndt = 1e-4\nduration = 0.2\nsample_time = 1e-3\n"
                          "[scenario]\nhook_speed_reference = \"-8 ft/min\"\n"
                          "[controller.drawworks]\ntype = \"lsc\"\npreset = \"prototype\"\nplant = \"file\"\n"
                          "plant_file = \"id/models.json\"\nplant_model = \"oe22\"\n";
  RunOptions so;
  so.quiet = true;
  so.out_dir = tmp.path() / "sim";
  nlohmann::json sj;
  // The job reads the identified plant (a missing file or model would throw InputError here), and
  // the loop-shaping design on it reports its margins.
  RunSimulateJob(JobFile::Parse(sim, tmp.path() / "sim.toml"), so, &sj);
  REQUIRE(sj.contains("design_margins"));
  CHECK(sj["design_margins"][0]["controller"] == "LSC");
  const std::string bad = sim.substr(0, sim.find("plant_model")) + "plant_model = \"nope\"\n";
  CHECK_THROWS_AS(RunSimulateJob(JobFile::Parse(bad, tmp.path() / "bad.toml"), so), InputError);
}

TEST_CASE("The cascaded-tanks example follows the benchmark protocol and beats the LTI reference",
          "[identify][app][shared_data]") {
  const fs::path example = fs::path(DERRICK_SOURCE_DIR) / "examples" / "cascaded_tanks.toml";
  const fs::path data = fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "cascaded_tanks" / "dataBenchmark.csv";
  if (!fs::exists(data)) {
    WARN("skipped: " << data << " is absent (shared data folder missing)");
    return;
  }
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "tanks";
  nlohmann::json summary;
  REQUIRE(RunIdentifyJob(JobFile::Load(example), o, &summary) == kExitOk);
  // The protocol: states from the first 5 validation samples, RMS after them, raw records.
  CHECK(summary["settings"]["initial_state"] == "estimate");
  CHECK(summary["settings"]["fit_skip"] == 5);
  double best_linear = 1e9, best_nonlinear = 1e9;
  for (const auto& m : summary["models"]) {
    for (const auto& e : m["experiments"]) {
      if (e["role"] != "validation") continue;
      const double rms = e["rms_error"].get<double>();
      CHECK(e["rms_error_unit"] == "V");
      double& best = m["structure"].get<std::string>().rfind("OE", 0) == 0 ? best_linear : best_nonlinear;
      best = std::min(best, rms);
    }
  }
  INFO("test RMS: best OE " << best_linear << " V, best block-oriented " << best_nonlinear << " V");
  // ../shared/data/README.md: LTI 0.588 V. The OE model is an LTI model too and lands on it (0.590
  // measured); the nonlinear ones must beat it.
  CHECK(best_linear < 0.60);
  CHECK(best_nonlinear < 0.588);
}

}  // namespace
}  // namespace derrick::app
