// `derrick observers` end to end on a short 9.3-style scenario: every method's estimate is checked
// against the simulation it ran on, and bad jobs are rejected before anything is written.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/support/quiet_run.h"
#include "apps/support/temp_dir.h"
#include "job/run_options.h"
#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"
#include "job/job_table.h"
#include "observers/observers_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const std::string kJob = R"(name = "obs"
[rig]
preset = "field"
pipes = 100
convention = "physical"
[plant]
type = "torsional"
sections = [2, 3]
[simulation]
dt = 1e-4
duration = 4.0
sample_time = 1e-3
log_interval = 1e-3
[scenario]
rotary_speed_reference = "60 rpm"
hook_speed = "3 ft/min"
rock_stiffness = { type = "step", time = 2.0, before = 100, after = 150, unit = "Pa" }
[controller.top_drive]
type = "pi"
kp = 2.0e4
ki = 2.0e5
[observers]
methods = ["thesis", "placement", "kalman", "joint_ekf"]
)";

// The baseline "no estimate" ISE, (7.11) with ω̂b = 0: ∫ωb² dt from the simulation the job wrote,
// on the samples the estimators are scored on.
double NoEstimateIse(const fs::path& dir, int sections) {
  const fs::path csv = dir / ("estimates_" + std::to_string(sections) + "_sections.csv");
  REQUIRE(fs::exists(csv));
  io::CsvOptions read;
  read.index_column = "time";
  const io::Dataset estimates = io::ReadCsvDataset(csv, read);
  const std::vector<double>& wb = estimates.Find("bit_speed_simulated").values;
  double ise = 0.0;
  for (size_t k = 1; k < estimates.rows(); ++k) ise += (estimates.index[k] - estimates.index[k - 1]) * wb[k] * wb[k];
  INFO("no-estimate ISE " << ise << " (rad/s)^2.s");
  CHECK(ise > 50.0);  // the bit turns at about 6 rad/s for seconds: a baseline worth beating
  return ise;
}

TEST_CASE("observers: each estimate is far better than none, and the thesis's gains are reported unstable",
          "[observers][app]") {
  TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.path() / "obs";
  nlohmann::json summary;
  REQUIRE(RunObserversJob(JobFile::Parse(kJob, tmp.path() / "obs.toml"), o, &summary) == kExitOk);
  REQUIRE(summary["cases"].size() == 2);
  for (const nlohmann::json& c : summary["cases"]) {
    const int sections = c["sections"];
    CHECK(c["order"] == 2 * sections);
    // The baseline "no estimate" ISE, ω̂b = 0: ∫ωb² dt from the written simulation.
    const double no_estimate = NoEstimateIse(o.out_dir, sections);
    for (const nlohmann::json& m : c["methods"]) {
      INFO("order " << c["order"] << ", " << m["method"]);
      REQUIRE(m["run"] == true);
      if (m["method"] == "thesis") {
        // (7.10) on this string: unstable, as AnalyseObserver computes, and the run says so.
        CHECK(m["eigenvalues"]["stable"] == false);
        CHECK(m["diverged_at_s"].is_number());
        continue;
      }
      REQUIRE(m["ise_bit_speed_rad2_per_s"].is_number());
      // An estimator that did not diverge has an estimate at every sample, the start (t = 0)
      // included: its columns hold no NaN (the first row was NaN for every method).
      {
        io::CsvOptions read;
        read.index_column = "time";
        const io::Dataset d =
            io::ReadCsvDataset(o.out_dir / ("estimates_" + std::to_string(sections) + "_sections.csv"), read);
        for (const char* q : {"bit_speed_", "rock_stiffness_", "torque_on_bit_"}) {
          const std::vector<double>& v = d.Find(q + m["method"].get<std::string>()).values;
          CHECK(std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }));
        }
      }
      // Every estimator's error is under 1 % of the no-estimate ISE.
      CHECK(m["ise_bit_speed_rad2_per_s"].get<double>() < 0.01 * no_estimate);
      if (m.contains("eigenvalues")) CHECK(m["eigenvalues"]["stable"] == true);
    }
  }
  for (const char* p : {"ise_bit_speed.png", "cost_per_step.png", "eigenvalues.png", "eigenvalues_thesis.png",
                        "report.md", "eigenvalues.csv"}) {
    CHECK(fs::exists(o.out_dir / p));
  }
}

TEST_CASE("observers: the MHE runs beside the joint EKF with finite ISEs, a cost and a real-time flag", "[observers][app][mhe]") {
  TempDir tmp;
  const RunOptions o = testing::QuietInto(tmp.path() / "mhe");
  std::string job = kJob;
  job.replace(job.find("sections = [2, 3]"), 17, "sections = [2, 5]");
  job.replace(job.find("duration = 4.0"), 14, "duration = 2.5");
  job.replace(job.find("methods = ["), std::string::npos, "methods = [\"joint_ekf\", \"mhe\"]\nmhe_max_order = 8\nmhe_window = 5\n");
  nlohmann::json summary;
  REQUIRE(RunObserversJob(JobFile::Parse(job, tmp.path() / "mhe.toml"), o, &summary) == kExitOk);
  REQUIRE(summary["cases"].size() == 2);
  for (const nlohmann::json& c : summary["cases"]) {
    REQUIRE(c["methods"].size() == 2);
    const nlohmann::json& mhe = c["methods"][1];
    REQUIRE(mhe["method"] == "mhe");
    INFO("order " << c["order"]);
    if (c["order"] > 8) {  // above mhe_max_order: skipped, and said why
      CHECK(mhe["run"] == false);
      CHECK(mhe["note"].get<std::string>().find("mhe_max_order") != std::string::npos);
      continue;
    }
    REQUIRE(mhe["run"] == true);
    for (const char* key : {"ise_bit_speed_rad2_per_s", "ise_rock_stiffness_pa2_s", "ise_torque_on_bit_n2m2_s"}) {
      REQUIRE(mhe[key].is_number());
      CHECK(std::isfinite(mhe[key].get<double>()));
    }
    // As for every estimator above: under 1 % of the no-estimate ISE.
    CHECK(mhe["ise_bit_speed_rad2_per_s"].get<double>() < 0.01 * NoEstimateIse(o.out_dir, c["sections"]));
    CHECK(mhe["step_ns"].get<double>() > 0.0);
    CHECK(mhe["real_time"].is_boolean());
    CHECK(mhe["real_time"] == (mhe["sample_ns"].get<double>() < 1e9 * c["sample_time_s"].get<double>()));
    CHECK(mhe["unconverged_solves"].is_number_integer());
    CHECK(mhe["step_cost_to_joint_ekf"].get<double>() ==
          Approx(mhe["step_ns"].get<double>() / c["methods"][0]["step_ns"].get<double>()));
  }
}

TEST_CASE("observers: the MHE's bit speed does not park on min_bit_speed as the bit starts to cut", "[observers][app][mhe]") {
  // The spin-up from rest with W trusted and ε free to move, where the W term's switch, evaluated on
  // the decision variables, let the solver drop W terms by holding ω̂b just below min_bit_speed
  // (0.1 rad/s) for 10 samples while the bit turned at 0.12-0.17 rad/s. The switch is now decided on
  // each sample's prediction and held during the solve.
  TempDir tmp;
  std::string job = kJob;
  job.replace(job.find("sections = [2, 3]"), 17, "sections = [2]");
  job.replace(job.find("duration = 4.0"), 14, "duration = 0.2");
  job.replace(job.find("methods = ["), std::string::npos,
              "methods = [\"mhe\"]\nwob_measurement_noise = 1e-2\nstiffness_noise = 1e6\nbit_model = \"plant\"\n");
  const RunOptions o = testing::QuietInto(tmp.path() / "out");
  REQUIRE(RunObserversJob(JobFile::Parse(job, tmp.path() / "spin.toml"), o) == kExitOk);
  io::CsvOptions read;
  read.index_column = "time";
  const io::Dataset d = io::ReadCsvDataset(tmp.path() / "out" / "estimates_2_sections.csv", read);
  const std::vector<double>&truth = d.Find("bit_speed_simulated").values, &mhe = d.Find("bit_speed_mhe").values;
  int run = 0, longest = 0;
  bool crossed = false;
  for (size_t k = 0; k < d.rows(); ++k) {
    if (truth[k] < 0.11) continue;  // the bit cuts, clearly above the switch
    crossed = true;
    run = std::abs(mhe[k] - 0.1) < 1e-5 ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  REQUIRE(crossed);
  INFO("samples in a row with the estimate within 1e-5 rad/s of min_bit_speed: " << longest);
  CHECK(longest < 3);
}

TEST_CASE("observers: bit_model = plant gives the joint EKF the plant's bit law", "[observers][app][bitlaw]") {
  TempDir tmp;
  std::string job = kJob;
  job.replace(job.find("sections = [2, 3]"), 17, "sections = [2]");
  job.replace(job.find("methods = ["), std::string::npos, "methods = [\"joint_ekf\"]\n");
  nlohmann::json by_law[2];
  for (int law = 0; law < 2; ++law) {
    const RunOptions o = testing::QuietInto(tmp.path() / ("law" + std::to_string(law)));
    const std::string text = job + (law == 1 ? "bit_model = \"plant\"\n" : "");
    REQUIRE(RunObserversJob(JobFile::Parse(text, tmp.path() / "law.toml"), o, &by_law[law]) == kExitOk);
  }
  const nlohmann::json& cutting = by_law[0]["cases"][0]["methods"][0];
  const nlohmann::json& plant = by_law[1]["cases"][0]["methods"][0];
  REQUIRE(plant["run"] == true);
  // As every estimator: under 1 % of the no-estimate ISE.
  CHECK(plant["ise_bit_speed_rad2_per_s"].get<double>() < 0.01 * NoEstimateIse(tmp.path() / "law1", 2));
  // The laws differ in the torque they put on the bit (the plant's here is the dry friction
  // Rb·W·μb, the thesis's ½Rb²εd), so the estimates do too.
  CHECK(plant["ise_torque_on_bit_n2m2_s"].get<double>() != cutting["ise_torque_on_bit_n2m2_s"].get<double>());
  INFO("torque-on-bit ISE, cutting law " << cutting["ise_torque_on_bit_n2m2_s"] << ", plant law " << plant["ise_torque_on_bit_n2m2_s"]);

  // A shock sub's torque is not in the law: refused at the key, before anything is written.
  std::string absorber = job + "bit_model = \"plant\"\n";
  absorber.replace(absorber.find("sections = [2]"), 14, "sections = [2]\nabsorber = true");
  const RunOptions bad = testing::QuietInto(tmp.path() / "absorber");
  CHECK_THROWS_WITH(RunObserversJob(JobFile::Parse(absorber, tmp.path() / "absorber.toml"), bad),
                    Catch::Contains("bit_model") && Catch::Contains("shock sub"));
  CHECK_FALSE(fs::exists(bad.out_dir));
}

TEST_CASE("observers: bad MHE keys are exit 2 naming the key", "[observers][app][mhe]") {
  TempDir tmp;
  const RunOptions o = testing::QuietInto(tmp.path() / "bad");
  for (const std::string& line :
       {"mhe_window = 0", "mhe_window = 5000", "mhe_max_order = 2", "mhe_arrival_prior = \"guess\"", "bit_model = \"exact\""}) {
    const std::string job = kJob + line + "\n";
    const std::string key = line.substr(0, line.find(' '));
    CHECK_THROWS_WITH(RunObserversJob(JobFile::Parse(job, tmp.path() / "b.toml"), o), Catch::Contains(key));
  }
  CHECK_FALSE(fs::exists(o.out_dir));
}

TEST_CASE("observers: a job for another plant or an unknown method is exit 2 with nothing written", "[observers][app]") {
  TempDir tmp;
  const RunOptions o = testing::QuietInto(tmp.path() / "bad");
  std::string hoist = kJob;
  hoist.replace(hoist.find("type = \"torsional\""), 18, "type = \"hoist\"");
  CHECK_THROWS_AS(RunObserversJob(JobFile::Parse(hoist, tmp.path() / "h.toml"), o), InputError);
  std::string method = kJob;
  method.replace(method.find("\"joint_ekf\"]"), 12, "\"magic\"]");
  CHECK_THROWS_WITH(RunObserversJob(JobFile::Parse(method, tmp.path() / "m.toml"), o), Catch::Contains("magic"));
  CHECK_FALSE(fs::exists(o.out_dir));
}

}  // namespace
}  // namespace derrick::app
