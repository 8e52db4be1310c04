// `derrick fit-rop` end to end: on a log generated from a known Bourgoyne–Young model (written here
// as a CSV in oilfield units) the job recovers the coefficients; the off-bottom rule removes exactly
// the rows it should; on the real FORGE log (when present) every window is fitted and reported.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "job/run_options.h"
#include "derrick/identification/rop_fit.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "job/job_table.h"
#include "rop/fit_rop_job.h"
#include "skip.h"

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
  // --plots png (the default): every figure once, as PNG (the residuals one per model), and the summary names them.
  CHECK(summary["plots"] == nlohmann::json({"rop_vs_depth.png", "holdout_r2.png", "rop_vs_depth_bourgoyne_young.png",
                                            "rop_vs_depth_bingham.png", "residuals_bourgoyne_young.png",
                                            "residuals_bingham.png"}));  // the job's two models
  CHECK_FALSE(fs::exists(o.out_dir / "rop_vs_depth.svg"));
  // A channel the log does not have: exit 2, nothing written.
  std::string bad = kJob;
  bad.replace(bad.find("rop = \"ROP\""), 11, "rop = \"Speed\"");
  o.out_dir = tmp.path() / "bad";
  CHECK_THROWS_AS(RunFitRopJob(JobFile::Parse(bad, tmp.path() / "bad.toml"), o), InputError);
  CHECK_FALSE(fs::exists(o.out_dir));
}

// A drilling log from a known Bourgoyne-Young model, 600 rows 1 ft apart, as the text of its rows
// ("depth_ft wob_klb rpm rop_ft_per_h gas"), so that the CSV, LAS and WITSML forms of it hold the
// same numbers. The gas column has no physical unit (a detector's count, 'Euc').
std::vector<std::vector<std::string>> KnownLogRows() {
  identification::RopModel truth;
  truth.coefficients = {1.3, 1.2e-4, 0, 0, 1.1, 0.7, 0, 0};
  truth.bit_diameter = 8.5 * units::kInch;
  std::mt19937 g(11);
  const auto u = [&g] { return static_cast<double>(g()) / 4294967296.0; };
  std::vector<std::vector<std::string>> rows;
  for (int k = 0; k < 600; ++k) {
    const double depth_ft = 5000.0 + k, wob_klb = 10.0 + 30.0 * u(), rpm = 60.0 + 120.0 * u();
    identification::RopSample x;
    x.depth = depth_ft * units::kFoot, x.wob = wob_klb * units::kKiloPoundForce, x.rotary_speed = rpm * units::kRpm;
    const double rop = identification::PredictRop(truth, x) / units::kFeetPerHour * std::exp(0.05 * (u() - 0.5));
    rows.push_back({std::to_string(depth_ft), std::to_string(wob_klb), std::to_string(rpm), std::to_string(rop),
                    std::to_string(0.5 + u())});
  }
  return rows;
}

void WriteKnownLog(const fs::path& dir) {
  const auto rows = KnownLogRows();
  std::ofstream csv(dir / "log.csv"), las(dir / "log.las"), xml(dir / "log.xml");
  csv << "Depth (ft),WOB (klb),RPM (rpm),ROP (ft/h),GAS (Euc)\n";
  las << "~V\n VERS. 2.0 :\n WRAP. NO :\n~W\n NULL. -999.25 :\n WELL. KNOWN :\n"
         "~C\n DEPT.FT :\n WOB .KLB :\n RPM .RPM :\n ROP .FT/HR :\n GAS .Euc :\n~A\n";
  xml << "<logs><log><name>known</name><indexType>measured depth</indexType><indexCurve>DEPT</indexCurve><logData>"
         "<mnemonicList>DEPT,WOB,RPM,ROP,GAS</mnemonicList><unitList>ft,klb,rpm,ft/h,Euc</unitList>\n";
  for (const auto& r : rows) {
    csv << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "," << r[4] << "\n";
    las << r[0] << " " << r[1] << " " << r[2] << " " << r[3] << " " << r[4] << "\n";
    xml << "<data>" << r[0] << "," << r[1] << "," << r[2] << "," << r[3] << "," << r[4] << "</data>\n";
  }
  xml << "</logData></log></logs>\n";
}

// kJob on `file` with the depth column `depth`, and `line` (e.g. `window = "0 ft"`) replacing the
// [fit] line that starts like it, or added to [fit].
std::string JobWith(const std::string& file, const std::string& depth, const std::string& line = "") {
  std::string job = kJob;
  job.replace(job.find("log.csv"), 7, file);
  job.replace(job.find("depth = \"Depth\""), 15, "depth = \"" + depth + "\"");
  if (!line.empty()) {
    const std::string key = line.substr(0, line.find(' '));
    const size_t at = job.find("\n" + key + " ");
    if (at != std::string::npos) {
      job.replace(at + 1, job.find('\n', at + 1) - at - 1, line);
    } else {
      job += line + "\n";
    }
  }
  return job;
}

// The 1-based line of `job` that starts with `key`, for the file:line an error must name.
std::string LineOf(const std::string& job, const std::string& key) {
  const size_t at = job.find("\n" + key);
  REQUIRE(at != std::string::npos);
  return ":" + std::to_string(2 + std::count(job.begin(), job.begin() + static_cast<long>(at), '\n')) + ":";
}

std::string ReadError(const std::string& job, const fs::path& dir) {
  try {
    ReadFitRopSpec(JobFile::Parse(job, dir / "rop.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("expected an InputError");
  return {};
}

TEST_CASE("fit-rop refuses a depth window that is not positive or that the log's spacing cannot fill, when the job is read",
          "[rop][app]") {
  TempDir tmp;
  WriteKnownLog(tmp.path());
  // These used to loop forever (0, negative: the window never advanced; 1e-20 m: depth + window == depth).
  for (const std::string window : {"window = \"0 ft\"", "window = \"-1000 ft\"", "window = 1e-20", "window = inf"}) {
    INFO(window);
    const std::string job = JobWith("log.csv", "Depth", window);
    CHECK_THAT(ReadError(job, tmp.path()), Catch::Contains("rop.toml" + LineOf(job, "window")) &&
                                               Catch::Contains("[fit.window]"));
    RunOptions o;
    o.quiet = true;
    o.out_dir = tmp.path() / "out";
    CHECK_THROWS_AS(RunFitRopJob(JobFile::Parse(job, tmp.path() / "rop.toml"), o), InputError);
    CHECK_FALSE(fs::exists(o.out_dir));
  }
  // The bound is the log's mean depth spacing: 599 ft of depth over 600 rows is 0.99833 ft, so a
  // 1-ft window is read (each holds about one row) and a 0.99-ft one is refused, saying why.
  CHECK_NOTHROW(ReadFitRopSpec(JobFile::Parse(JobWith("log.csv", "Depth", "window = \"1 ft\""), tmp.path() / "rop.toml")));
  CHECK_THAT(ReadError(JobWith("log.csv", "Depth", "window = \"0.99 ft\""), tmp.path()),
             Catch::Contains("mean depth spacing") && Catch::Contains("600 rows") && Catch::Contains("log.csv"));
  // holdout_mode = "blocks": a block must fit 1/holdout times in a window, and not be tiny.
  const std::string blocks = JobWith("log.csv", "Depth", "holdout_mode = \"blocks\"");
  CHECK_THAT(ReadError(JobWith("log.csv", "Depth", "block_length = \"600 ft\"") + "holdout_mode = \"blocks\"\n", tmp.path()),
             Catch::Contains("[fit.block_length]") && Catch::Contains("every 4th"));
  CHECK_THAT(ReadError(blocks + "block_length = 1e-20\n", tmp.path()), Catch::Contains("[fit.block_length]"));
  CHECK_THAT(ReadError(blocks + "block_length = \"0 ft\"\n", tmp.path()), Catch::Contains("[fit.block_length]"));
}

TEST_CASE("fit-rop: a zero bit diameter, a one-row log and a column in the wrong quantity are named in the job",
          "[rop][app]") {
  TempDir tmp;
  WriteKnownLog(tmp.path());
  const std::string zero = JobWith("log.csv", "Depth", "bit_diameter = \"0 in\"");
  CHECK_THAT(ReadError(zero, tmp.path()), Catch::Contains("rop.toml" + LineOf(zero, "bit_diameter")) &&
                                              Catch::Contains("[fit.bit_diameter]") && Catch::Contains("expected a bit diameter of 1 ... 60 in"));
  std::ofstream(tmp.path() / "one.csv") << "Depth (ft),WOB (klb),RPM (rpm),ROP (ft/h)\n5000,10,60,20\n";
  CHECK_THAT(ReadError(JobWith("one.csv", "Depth"), tmp.path()),
             Catch::Contains("[data.file]") && Catch::Contains("one.csv") && Catch::Contains("at least 2 rows"));
  std::string rpm_as_wob = JobWith("log.csv", "Depth");
  rpm_as_wob.replace(rpm_as_wob.find("wob = \"WOB\""), 11, "wob = \"RPM\"");
  CHECK_THAT(ReadError(rpm_as_wob, tmp.path()), Catch::Contains("[data.wob]") && Catch::Contains("'RPM'") &&
                                                    Catch::Contains("expected a unit of N"));
}

TEST_CASE("fit-rop on the LAS and WITSML forms of a log: the depth index by its name, the same fits as the CSV",
          "[rop][app]") {
  TempDir tmp;
  WriteKnownLog(tmp.path());
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  const auto run = [&](const std::string& job, const std::string& out) {
    o.out_dir = tmp.path() / out;
    nlohmann::json summary;
    REQUIRE(RunFitRopJob(JobFile::Parse(job, tmp.path() / (out + ".toml")), o, &summary) == kExitOk);
    return summary;
  };
  // The CSV's depth is a column; the LAS log's is its index curve DEPT, the WITSML log's its
  // <indexCurve>. Every file also has a GAS curve in 'Euc', a unit derrick does not know and the
  // job does not use: it must not stop the file from being read.
  const nlohmann::json csv = run(JobWith("log.csv", "Depth"), "csv");
  const nlohmann::json las = run(JobWith("log.las", "DEPT"), "las");
  const nlohmann::json xml = run(JobWith("log.xml", "DEPT"), "xml");
  REQUIRE(csv["windows"].size() == 1);
  CHECK(las["filter"] == csv["filter"]);
  CHECK(las["windows"] == csv["windows"]);
  CHECK(xml["windows"] == csv["windows"]);
  // Using the gas curve is refused, naming the curve, its unit and the file.
  for (const std::string& file : {"log.csv", "log.las", "log.xml"}) {
    std::string job = JobWith(file, file == "log.csv" ? "Depth" : "DEPT");
    job.replace(job.find("rop = \"ROP\""), 11, "rop = \"GAS\"");
    CHECK_THAT(ReadError(job, tmp.path()), Catch::Contains("[data.rop]") && Catch::Contains(file) &&
                                               Catch::Contains("'GAS'") && Catch::Contains("'Euc'") &&
                                               Catch::Contains("units = {"));
    // Given a unit in the job, it can be used (here as if it were a ROP in ft/h).
    job.replace(job.find("[data]\n"), 7, "[data]\nunits = { GAS = \"ft/h\" }\n");
    CHECK_NOTHROW(ReadFitRopSpec(JobFile::Parse(job, tmp.path() / "gas.toml")));
  }
}

TEST_CASE("fit-rop on the Utah FORGE 58-32 log: every window fitted, the reduction reported", "[rop][app][shared_data]") {
  const fs::path example = fs::path(DERRICK_SOURCE_DIR) / "examples" / "forge_rop_fit.toml";
  if (!fs::exists(fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "utah_forge_58-32" / "Well_58-32.csv")) {
    DERRICK_SKIP("the shared data folder is absent");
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
