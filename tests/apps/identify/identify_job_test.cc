// `derrick identify` end to end: a transfer function fitted to a generated prototype log, written
// to models.json, and loaded as the design plant of a loop-shaping controller in a simulate job.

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

}  // namespace
}  // namespace derrick::app
