// `derrick fit-rop` end to end: on a log generated from a known Bourgoyne–Young model (written here
// as a CSV in oilfield units) the job recovers the coefficients; the off-bottom rule removes exactly
// the rows it should; on the real FORGE log (when present) every window is fitted and reported.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "cli/run_options.h"
#include "derrick/identification/rop_fit.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "job/job_table.h"
#include "rop/fit_rop_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const char* kJob = R"(name = "rop"
[data]
file = "log.csv"
depth = "Depth"
wob = "WOB"
rotary_speed = "RPM"
rop = "ROP"
[filter]
min_wob = "2 klb"
[fit]
models = ["bourgoyne_young", "bingham"]
window = "2000 ft"
holdout = 0.25
bit_diameter = "8.5 in"
)";

TEST_CASE("fit-rop recovers a known Bourgoyne-Young model from a log, and filters off-bottom rows", "[rop][app]") {
  TempDir tmp;
  identification::RopModel truth;
  truth.coefficients = {1.3, 1.2e-4, 0, 0, 1.1, 0.7, 0, 0};
  truth.bit_diameter = 8.5 * units::kInch;
  std::mt19937 g(7);
  const auto u = [&g] { return static_cast<double>(g()) / 4294967296.0; };
  {
    std::ofstream csv(tmp.path() / "log.csv");
    csv << "Depth (ft),WOB (klb),RPM (rpm),ROP (ft/h)\n";
    for (int k = 0; k < 4000; ++k) {
      const double depth_ft = 5000.0 + k;
      // Every 100th row off bottom (WOB 0): the rule must drop exactly these 40.
      const double wob_klb = k % 100 == 0 ? 0.0 : 10.0 + 30.0 * u(), rpm = 60.0 + 120.0 * u();
      identification::RopSample x;
      x.depth = depth_ft * units::kFoot, x.wob = wob_klb * units::kKiloPoundForce, x.rotary_speed = rpm * units::kRpm;
      const double rop = wob_klb > 0 ? identification::PredictRop(truth, x) / units::kFeetPerHour * std::exp(0.05 * (u() - 0.5)) : 0.0;
      csv << depth_ft << "," << wob_klb << "," << rpm << "," << rop << "\n";
    }
  }
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "out";
  nlohmann::json summary;
  REQUIRE(RunFitRopJob(JobFile::Parse(kJob, tmp.path() / "rop.toml"), o, &summary) == kExitOk);
  CHECK(summary["filter"]["kept"] == 3960);
  CHECK(summary["filter"]["removed"]["WOB below min_wob"] == 40);
  REQUIRE(summary["windows"].size() == 2);
  for (const auto& w : summary["windows"]) {
    const auto& by = w["fits"][0];
    REQUIRE(by["model"] == "bourgoyne_young");
    CHECK(by["coefficients"]["a5"]["value"].get<double>() == Approx(1.1).margin(0.01));
    CHECK(by["coefficients"]["a6"]["value"].get<double>() == Approx(0.7).margin(0.01));
    CHECK(by["holdout"]["r2_log"].get<double>() > 0.99);
    CHECK(by["coefficients"]["a7"]["estimated"] == false);
  }
  CHECK(fs::exists(o.out_dir / "rop_models.json"));
  CHECK(fs::exists(o.out_dir / "rop_vs_depth.png"));
  // --plots png (the default): the three figures once each, as PNG, and the summary names them.
  CHECK(summary["plots"] == nlohmann::json({"rop_vs_depth.png", "residuals.png", "holdout_r2.png"}));
  CHECK_FALSE(fs::exists(o.out_dir / "rop_vs_depth.svg"));
  // A channel the log does not have: exit 2, nothing written.
  std::string bad = kJob;
  bad.replace(bad.find("rop = \"ROP\""), 11, "rop = \"Speed\"");
  o.out_dir = tmp.path() / "bad";
  CHECK_THROWS_AS(RunFitRopJob(JobFile::Parse(bad, tmp.path() / "bad.toml"), o), InputError);
  CHECK_FALSE(fs::exists(o.out_dir));
}

TEST_CASE("fit-rop on the Utah FORGE 58-32 log: every window fitted, the reduction reported", "[rop][app][shared_data]") {
  const fs::path example = fs::path(DERRICK_SOURCE_DIR) / "examples" / "forge_rop_fit.toml";
  if (!fs::exists(fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "utah_forge_58-32" / "Well_58-32.csv")) {
    WARN("skipped: the shared data folder is absent");
    return;
  }
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "forge";
  nlohmann::json summary;
  REQUIRE(RunFitRopJob(JobFile::Load(example), o, &summary) == kExitOk);
  CHECK(summary["filter"]["rows"] == 7311);
  int removed = 0;
  for (const auto& [why, n] : summary["filter"]["removed"].items()) removed += n.get<int>();
  CHECK(summary["filter"]["kept"].get<int>() + removed == 7311);
  CHECK(summary["windows"].size() >= 7);
  for (const auto& w : summary["windows"]) {
    REQUIRE(w["fits"].size() == 3);
    const std::string held = w["fits"][0]["held"];
    CHECK_THAT(held, Catch::Contains("a3") && Catch::Contains("a4") && Catch::Contains("a7"));
    CHECK(std::isfinite(w["fits"][0]["holdout"]["r2"].get<double>()));
  }
}

}  // namespace
}  // namespace derrick::app
