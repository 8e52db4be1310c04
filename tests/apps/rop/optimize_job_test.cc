// `derrick optimize` end to end: the same bit run written in oilfield units and in SI gives the same
// optimum (and (3.38)); impossible limits end as "infeasible" with exit 1, never as an optimum.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "job/run_options.h"
#include "derrick/input_error.h"
#include "derrick/model/rop_model.h"
#include "derrick/units/units.h"
#include "job/job_table.h"
#include "rop/optimize_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const std::string kOilfield = R"(name = "oilfield"
[optimize]
objective = "min_cost_per_foot"
[limits]
max_wob = "80 klb"
max_rotary_speed = "400 rpm"
[wear]
abrasiveness = "20 h"
[costs]
trip_time = "10 h"
[normals]
threshold_klb_per_in = 0.5
[bit]
diameter = "8.5 in"
[[interval]]
depth = "8000 ft"
pore_gradient = "9 ppg"
jet_force = "1000 lbf"
a = [1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4]
)";

// The same job with every quantity as a plain SI number.
const std::string kSi = R"(name = "si"
[optimize]
objective = "min_cost_per_foot"
[limits]
max_wob = 355857.72922084
max_rotary_speed = 41.8879020478639
[wear]
abrasiveness = 72000
[costs]
trip_time = 36000
[normals]
threshold_klb_per_in = 0.5
[bit]
diameter = 0.2159
[[interval]]
depth = 2438.4
pore_gradient = 1078.437845852073
jet_force = 4448.2216152605
a = [1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4]
)";

nlohmann::json Run(const std::string& text, const fs::path& dir, int expected_code) {
  RunOptions o;
  o.quiet = true;
  o.out_dir = dir;
  nlohmann::json summary;
  CHECK(RunOptimizeJob(JobFile::Parse(text, dir.parent_path() / "job.toml"), o, &summary) == expected_code);
  return summary;
}

TEST_CASE("optimize: oilfield units and SI give the same optimum, at (3.38), confirmed by SLSQP", "[optimize][app]") {
  TempDir tmp;
  const nlohmann::json a = Run(kOilfield, tmp.path() / "a", kExitOk), b = Run(kSi, tmp.path() / "b", kExitOk);
  const nlohmann::json& ia = a["problems"][0]["solution"]["intervals"][0];
  const nlohmann::json& ib = b["problems"][0]["solution"]["intervals"][0];
  CHECK(ia["wob_n"].get<double>() == Approx(ib["wob_n"].get<double>()).epsilon(1e-9));
  CHECK(ia["rotary_speed_rad_per_s"].get<double>() == Approx(ib["rotary_speed_rad_per_s"].get<double>()).epsilon(1e-9));
  model::BourgoyneYoungCoefficients c;
  c.a = {1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4};
  CHECK(ia["wob_klb"].get<double>() / 8.5 == Approx(model::OptimumWobPerDiameter(c, 1.84, 7.0, 0.5)).epsilon(1e-7));
  CHECK(a["problems"][0]["cross_check_relative_objective_difference"].get<double>() < 1e-8);
  // [[interval]] jobs have no logged medians: schedule.csv has no logged columns (they were nan).
  std::ifstream csv(tmp.path() / "a" / "schedule.csv");
  std::string header;
  std::getline(csv, header);
  CHECK(header.find("wob [N]") != std::string::npos);
  CHECK(header.find("logged") == std::string::npos);
}

TEST_CASE("optimize: a stick-slip safe region above the RPM limit within the WOB limits is infeasible, exit 1", "[optimize][app]") {
  TempDir tmp;
  // Safe only beyond 80 klb (Nmin falls to 100 rpm at 100 klb), and max_wob is 80 klb: no point is
  // both safe and within the limits, which only the solve can tell.
  std::string job = kOilfield;
  job.replace(job.find("[wear]"), 6,
              "[limits.stick_slip]\nwob = {values = [0, 80, 100], unit = \"klb\"}\n"
              "min_rotary_speed = {values = [450, 450, 100], unit = \"rpm\"}\n[wear]");
  const nlohmann::json s = Run(job, tmp.path() / "inf", kExitJobFailed);
  CHECK(s["problems"][0]["solution"]["status"] == "infeasible");
  CHECK(s["problems"][0]["cross_check"]["status"] == "infeasible");
  // Every point of the region above the limit: the inputs contradict each other, exit 2.
  std::string above = kOilfield;
  above.replace(above.find("[wear]"), 6,
                "[limits.stick_slip]\nwob = {values = [0, 100], unit = \"klb\"}\n"
                "min_rotary_speed = {values = [450, 450], unit = \"rpm\"}\n[wear]");
  RunOptions ao;
  ao.quiet = true;
  ao.out_dir = tmp.path() / "above";
  CHECK_THROWS_WITH(RunOptimizeJob(JobFile::Parse(above, tmp.path() / "a.toml"), ao),
                    Catch::Contains("[limits.stick_slip.min_rotary_speed] every point of the safe region"));
  CHECK_FALSE(fs::exists(ao.out_dir));
  // A missing fit-rop result is a bad input: exit 2, nothing written.
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "missing";
  const std::string from = kOilfield.substr(0, kOilfield.find("[normals]")) + "[intervals]\nfrom_fit = \"nope.json\"\n";
  CHECK_THROWS_WITH(RunOptimizeJob(JobFile::Parse(from, tmp.path() / "f.toml"), o), Catch::Contains("[intervals.from_fit]"));
  CHECK_FALSE(fs::exists(o.out_dir));
  // The fit's normalisations and bit are its coefficients': a job's own beside from_fit are refused.
  const std::string with_normals = kOilfield.substr(0, kOilfield.find("[bit]")) + "[intervals]\nfrom_fit = \"nope.json\"\n";
  CHECK_THROWS_WITH(RunOptimizeJob(JobFile::Parse(with_normals, tmp.path() / "f.toml"), o),
                    Catch::Contains("[normals] is taken from the fit"));
  const std::string with_bit = kOilfield.substr(0, kOilfield.find("[normals]")) + "[bit]\ndiameter = \"8.5 in\"\n" +
                               "[intervals]\nfrom_fit = \"nope.json\"\n";
  CHECK_THROWS_WITH(RunOptimizeJob(JobFile::Parse(with_bit, tmp.path() / "f.toml"), o), Catch::Contains("[bit.diameter] is taken from the fit"));
  CHECK_FALSE(fs::exists(o.out_dir));
}

TEST_CASE("optimize: the simulated stick-slip safe region binds the cost-per-foot optimum", "[optimize][app]") {
  TempDir tmp;
  const std::string job = std::string(R"(name = "safe"
[optimize]
objective = "min_cost_per_foot"
[limits]
min_wob = "110 N"
max_wob = "135 N"
max_rotary_speed = "220 rpm"
[limits.stick_slip.simulate]
hook_speeds = { values = [200, 500, 1000], unit = "ft/min" }
rock_stiffness = "150 Pa"
min_rotary_speed = "5 rpm"
duration = "12 s"
[bit]
diameter = "8.5 in"
[[interval]]
depth = "8000 ft"
a = [1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4]
)");
  const nlohmann::json s = Run(job, tmp.path() / "safe", kExitOk);
  const nlohmann::json& map = s["stick_slip_map"];
  REQUIRE(map["wob_n"].size() == 3);
  const nlohmann::json& x = s["problems"][0]["solution"]["intervals"][0];
  // Without the region the cost falls with RPM down to the bracket's 5 rpm; with it, N = Nmin(W).
  const std::vector<std::string> active = x["active_limits"];
  CHECK(std::find(active.begin(), active.end(), "stick_slip") != active.end());
  const std::vector<double> w = map["wob_n"], n = map["min_rotary_speed_rad_per_s"];
  const double wob = x["wob_n"], speed = x["rotary_speed_rad_per_s"];
  double nmin = n.front();
  for (size_t k = 1; k < w.size(); ++k) {
    if (wob <= w[k] && wob >= w[k - 1]) nmin = n[k - 1] + (wob - w[k - 1]) * (n[k] - n[k - 1]) / (w[k] - w[k - 1]);
  }
  if (wob > w.back()) nmin = n.back();
  CHECK(speed == Approx(nmin).epsilon(1e-6));
}

}  // namespace
}  // namespace derrick::app
