// Numbers the docs quote, recomputed: a doc that says what a run gives must say what a run gives
// (issue 16, item 9: docs/controllers.md had the 4th-order ESO best and the rotational results equal
// to 5 digits, which no run gave).

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/docs/doc_text.h"
#include "apps/support/temp_dir.h"
#include "apps/support/quiet_run.h"
#include "job/headline.h"
#include "job/job_table.h"
#include "job/run_options.h"
#include "identify/identify_job.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

TEST_CASE("docs/controllers.md quotes the ESO-order ISEs that examples/adrc_observer_orders.toml gives (Tables 9.4-9.5)",
          "[docs][app]") {
  testing::TempDir tmp;
  RunOptions o = testing::QuietInto(tmp.path() / "out");
  nlohmann::json s;
  const fs::path root(DERRICK_SOURCE_DIR);
  REQUIRE(RunSimulateJob(JobFile::Load(root / "examples" / "adrc_observer_orders.toml"), o, &s) == kExitOk);
  const std::string doc = testing::RepositoryText("docs/controllers.md");
  const nlohmann::json& cases = s["cases"];
  REQUIRE(cases.size() == 3);  // ESO orders 2, 3, 4
  const char* names[] = {"2nd", "3rd", "4th"};
  for (int i = 0; i < 3; ++i) {
    for (const char* loop : {"hoist_loop", "rotary_loop"}) {
      const std::string quoted = std::string(names[i]) + " " + testing::DocNumber(cases[i][loop]["ise"].get<double>());
      INFO(quoted);
      CHECK(doc.find(quoted) != std::string::npos);
    }
  }
  // The ranking the doc states.
  CHECK(cases[2]["rotary_loop"]["ise"] < cases[1]["rotary_loop"]["ise"]);
  CHECK(cases[1]["rotary_loop"]["ise"] < cases[0]["rotary_loop"]["ise"]);
  CHECK(cases[1]["hoist_loop"]["ise"] <= cases[2]["hoist_loop"]["ise"]);
  CHECK(cases[2]["hoist_loop"]["ise"] <= cases[0]["hoist_loop"]["ise"]);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// The README shows the demo's terminal output verbatim: every line of the tune headline but the
// one with the solver's wall time must be there as the demo prints it.
TEST_CASE("README.md's demo output is what the demo's tune job prints", "[docs][app]") {
  testing::TempDir tmp;
  RunOptions o = testing::QuietInto(tmp.path() / "demo");
  nlohmann::json s;
  const std::filesystem::path job = std::filesystem::path(DERRICK_SOURCE_DIR) / "examples" / "tune_vertical_cpid.toml";
  REQUIRE(RunTuneJob(JobFile::Load(job), o, &s) == kExitOk);
  const std::string readme = testing::RepositoryText("README.md");
  std::istringstream lines(TuneHeadline(s));
  std::string line;
  int checked = 0;
  while (std::getline(lines, line)) {
    if (line.find(" s (") != std::string::npos) continue;  // "converged after 3 iterations in 0.15 s (...)": a timing
    INFO(line);
    CHECK(readme.find(line + "\n") != std::string::npos);
    ++checked;
  }
  CHECK(checked >= 14);  // the cost line, 8 gains with their header, 5 metrics with theirs
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// The row of docs/tuning.md's per-job table that names `job`.
std::string TuningTableRow(const std::string& doc, const std::string& job) {
  const size_t at = doc.find("| `" + job + "`");
  if (at == std::string::npos) return "";
  return doc.substr(at, doc.find('\n', at) - at);
}

// The fast rows of docs/tuning.md's per-job table (under a second each): the cost before and after
// and the iterations as the bounded method gives them today. The slow rows (ADRC, FEL2, the
// rotational CPID, robust, scheduled: 2-17 s each) are covered by the benchmark README's figures.
TEST_CASE("docs/tuning.md's per-job table quotes what the fast tune examples give", "[docs][app]") {
  const std::string doc = testing::RepositoryText("docs/tuning.md");
  for (const char* job : {"tune_vertical_lsc.toml", "tune_vertical_fel1.toml", "tune_vertical_smc.toml",
                          "tune_rotational_adrc.toml"}) {
    testing::TempDir tmp;
    RunOptions o = testing::QuietInto(tmp.path() / "out");
    nlohmann::json s;
    REQUIRE(RunTuneJob(JobFile::Load(std::filesystem::path(DERRICK_SOURCE_DIR) / "examples" / job), o, &s) ==
            kExitOk);
    const nlohmann::json& solver = s["solver"];
    const std::string row = TuningTableRow(doc, job);
    const int iterations = solver["iterations"].get<int>();
    const std::string quoted = testing::DocNumber(solver["initial_cost"].get<double>()) + " → " +
                               testing::DocNumber(solver["final_cost"].get<double>()) + ", converged in " +
                               std::to_string(iterations) + (iterations == 1 ? " iteration" : " iterations");
    INFO(job << ": " << quoted << "\nrow: " << row);
    CHECK(solver["status"] == "converged");
    CHECK(row.find(quoted) != std::string::npos);
  }
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// docs/controllers.md's emergency-stop table: each example's speed at the trigger, time to rest,
// stopping distance, distance to the limit and peak deceleration, to three digits, as its run gives them.
TEST_CASE("docs/controllers.md quotes the stops that the examples/estop_*.toml give", "[docs][app][estop]") {
  const std::string doc = testing::RepositoryText("docs/controllers.md");
  const fs::path root(DERRICK_SOURCE_DIR);
  testing::TempDir tmp;
  const auto g3 = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return std::string(buf);
  };
  for (const char* example : {"estop_cat0_button", "estop_cat0_power_loss", "estop_cat2_slack_cable",
                              "estop_soft_trip_joystick", "estop_cat2_brake_only_encoder",
                              "estop_overspeed_escalation", "estop_station_passed", "estop_overload_drilling"}) {
    nlohmann::json s;
    REQUIRE(RunSimulateJob(JobFile::Load(root / "examples" / (std::string(example) + ".toml")),
                           testing::QuietInto(tmp.path() / example), &s) == kExitOk);
    const nlohmann::json& e = s["cases"][0]["emergency_stop"];
    const size_t at = doc.find("| `" + std::string(example) + "`");
    REQUIRE(at != std::string::npos);
    const std::string row = doc.substr(at, doc.find('\n', at) - at);
    const std::string numbers = " | " + g3(e["hook_speed_at_trigger_m_per_s"].get<double>() / 0.00508) + " | " +
                                g3(e["time_to_rest_s"].get<double>()) + " | " + g3(e["stopping_distance_m"].get<double>()) +
                                " | " + g3(e["distance_to_travel_limit_m"].get<double>()) + " | " +
                                g3(e["peak_deceleration_m_per_s2"].get<double>()) + " |";
    INFO(row << "\nexpected to end with" << numbers);
    CHECK(row.size() >= numbers.size());
    CHECK(row.substr(row.size() - numbers.size()) == numbers);
  }
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// The grey-box hoist's numbers in the README: the example's data changed under it once (the
// case-2 generator) and the README kept quoting a validation fit of 93.2 % that had become -147 %.
TEST_CASE("README.md quotes what examples/identify_prototype_greybox.toml gives", "[docs][app][greybox]") {
  // The paragraph that quotes the example, not anywhere in the README (96.2 % could stand elsewhere).
  const std::string whole = testing::RepositoryText("README.md");
  const size_t at = whole.find("derrick's prototype hoist on its own simulated open-loop logs");
  REQUIRE(at != std::string::npos);
  const std::string readme = whole.substr(at, whole.find("\n\n", at) - at);
  const fs::path root(DERRICK_SOURCE_DIR);
  testing::TempDir tmp;
  nlohmann::json s;
  RunOptions o = testing::QuietInto(tmp.path() / "out");
  o.plots = PlotFormats::kNone;
  REQUIRE(RunIdentifyJob(JobFile::Load(root / "examples" / "identify_prototype_greybox.toml"), o, &s) == kExitOk);
  const nlohmann::json& law = s["laws"][0];
  char mass[32];
  std::snprintf(mass, sizeof mass, "m_top = %.3f kg", law["parameters"][0]["value"].get<double>());
  CHECK(readme.find(mass) != std::string::npos);
  for (const nlohmann::json& e : law["experiments"]) {
    char fit[32];
    std::snprintf(fit, sizeof fit, "%.1f %%", e["outputs"]["hook_speed"]["fit_percent"].get<double>());
    INFO(e["experiment"].get<std::string>() << ": " << fit);
    CHECK(readme.find(fit) != std::string::npos);
  }
}

}  // namespace
}  // namespace derrick::app
