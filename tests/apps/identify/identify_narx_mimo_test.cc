// `derrick identify` with a multi-input, multi-output NARX model: per-output lag rows read from the
// job, fit % per output, models.json naming its channels and read back to reproduce the fit, and a
// simulation of it driven by one signal per input.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "apps/support/quiet_run.h"
#include "apps/support/temp_dir.h"
#include "derrick/identification/narx_model.h"
#include "identify/identify_job.h"
#include "job/model_json.h"
#include "job/run_options.h"
#include "simulate/simulate_job.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

TEST_CASE("identify fits a 2 x 2 NARX model, models.json names its channels, and the entry reproduces the fit",
          "[identify][app][narx][mimo]") {
  namespace id = identification;
  testing::TempDir tmp;
  const int n = 1500;
  {
    // y1 reads y2's past and y2 reads y1's; y2 has a product of y1's past and its input.
    std::ofstream csv(tmp.path() / "mimo.csv");
    csv << "time [s],f1 [N],f2 [N],x1 [m],x2 [m]\n";
    csv.precision(17);
    double y1 = 0, y2 = 0, u1 = 0, u2 = 0;
    for (int t = 0; t < n; ++t) {
      const double n1 = 0.6 * y1 + 0.2 * y2 + 0.5 * u1;
      const double n2 = 0.3 * y1 + 0.5 * y2 + 0.15 * y1 * u2 + 0.4 * u2;
      y1 = n1, y2 = n2;
      u1 = std::sin(0.07 * t) + 0.5 * std::sin(0.43 * t + 1.0);
      u2 = std::cos(0.031 * t) + 0.4 * std::sin(0.29 * t);
      csv << 0.1 * t << "," << u1 << "," << u2 << "," << y1 << "," << y2 << "\n";
    }
  }
  const fs::path job = tmp.path() / "narx.toml";
  const std::string head = R"(name = "mimo_narx"
[identify]
starts = 1
[[experiment]]
name = "est"
file = "mimo.csv"
index_column = "time"
inputs = ["f1", "f2"]
outputs = ["x1", "x2"]
[[model]]
name = "narx"
type = "narx"
degree = 2
max_terms = 8
)";
  // Each output's own input only (nu rows), both outputs' pasts in each equation (ny as a table).
  std::ofstream(job) << head << "ny = { x1 = [1, 1], x2 = [1, 1] }\nnu = [[1, 0], [0, 1]]\nnk = 1\n";
  RunOptions o = testing::QuietInto(tmp.path() / "id");
  nlohmann::json s;
  REQUIRE(RunIdentifyJob(JobFile::Load(job), o, &s) == kExitOk);
  const nlohmann::json& m = s["models"][0];
  CHECK(m["structure"] == "NARX ny=[1 1; 1 1] nu=[1 0; 0 1] nk=1 degree 2, 2 outputs x 2 inputs");
  const nlohmann::json& sel = m["term_selection"];
  REQUIRE(sel["outputs"].size() == 2);
  CHECK(sel["outputs"][1]["output"] == "x2");
  CHECK(sel["outputs"][0]["candidates"] == 10);  // C(3 + 2, 2): y1, y2 and the one input of each equation
  const nlohmann::json& outputs = m["experiments"][0]["outputs"];
  REQUIRE(outputs.size() == 2);
  for (const nlohmann::json& out : outputs) CHECK(out["fit_percent"].get<double>() > 99.0);  // the system is in the class

  const IdentifiedModelEntry back = ReadIdentifiedModel(o.out_dir / "models.json", "narx");
  REQUIRE(std::holds_alternative<id::NarxModel>(back.model));
  const id::NarxModel& model = std::get<id::NarxModel>(back.model);
  CHECK(model.orders.outputs == 2);
  CHECK(model.orders.input_lags == std::vector<std::vector<int>>{{1, 0}, {0, 1}});
  REQUIRE(back.outputs.size() == 2);
  CHECK(back.outputs[1].name == "x2");
  CHECK(back.inputs[0].unit == "N");
  // The fit's cost from the file: both outputs' free run from rest.
  std::ifstream in(tmp.path() / "mimo.csv");
  std::string line;
  std::getline(in, line);
  id::MimoRecord r{{{}, {}}, {{}, {}}};
  for (double t, a, b, c, d; std::getline(in, line);) {
    std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &t, &a, &b, &c, &d);
    r.u[0].push_back(a), r.u[1].push_back(b), r.y[0].push_back(c), r.y[1].push_back(d);
  }
  const std::vector<std::vector<double>> y = id::Simulate(model, r);
  double cost = 0.0;
  for (int j = 0; j < 2; ++j) {
    for (int t = 0; t < n; ++t) cost += (r.y[j][t] - y[j][t]) * (r.y[j][t] - y[j][t]);
  }
  CHECK(cost == Approx(m["cost_sum_squared_error"].get<double>()).epsilon(1e-9));
  CHECK_THROWS_WITH(SimulateIdentified(back.model, std::vector<double>(10, 0.0)), Catch::Contains("2 inputs and 2 outputs"));
  // As a plant of `derrick simulate`: one signal per input, by name; a single `input` is refused at its key.
  const fs::path sim = tmp.path() / "sim.toml";
  const std::string sim_head = "name = \"mimo_plant\"\n[plant]\ntype = \"identified\"\nmodel_file = \"id/models.json\"\nmodel = \"narx\"\n"
                               "[simulation]\nduration = 20.0\n[scenario]\n";
  std::ofstream(sim) << sim_head << "input = { type = \"sine\", amplitude = 1.0, frequency = 0.2, unit = \"N\" }\n";
  CHECK_THROWS_WITH(RunSimulateJob(JobFile::Load(sim), o), Catch::Contains("[scenario.input]") && Catch::Contains("inputs = { f1 = ..., f2 = ... }"));
  std::ofstream(sim) << sim_head << "inputs = { f1 = { type = \"sine\", amplitude = 1.0, frequency = 0.2, unit = \"N\" }, "
                                    "f2 = { type = \"step\", time = 3.0, before = 0.0, after = 0.5, unit = \"N\" } }\n";
  RunOptions so = o;
  so.out_dir = tmp.path() / "sim";
  nlohmann::json ss;
  REQUIRE(RunSimulateJob(JobFile::Load(sim), so, &ss) == kExitOk);
  REQUIRE(ss["outputs"].size() == 2);
  CHECK(ss["outputs"][1]["name"] == "x2");
  CHECK(ss["outputs"][1]["unit"] == "m");
  // Both outputs' free run of the model on the two signals sampled every 0.1 s: the job's numbers exactly.
  id::MimoRecord drive{{{}, {}}, {}};
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.1 * k;
    drive.u[0].push_back(std::sin(2.0 * M_PI * 0.2 * t));
    drive.u[1].push_back(t >= 3.0 ? 0.5 : 0.0);
  }
  const std::vector<std::vector<double>> expected = id::Simulate(model, drive);
  for (int j = 0; j < 2; ++j) CHECK(ss["outputs"][j]["final"].get<double>() == expected[j].back());
  CHECK(fs::exists(so.out_dir / "timeseries.csv"));
  // An input the model does not have is a key nobody reads.
  std::ofstream(sim) << sim_head << "inputs = { f1 = 1.0, f2 = 0.0, f3 = 2.0 }\n";
  CHECK_THROWS_WITH(RunSimulateJob(JobFile::Load(sim), o), Catch::Contains("f3"));

  // Lag rows that do not fit the channels, and a channel that does not exist, are refused at their key.
  std::ofstream(job) << head << "ny = [[1, 1]]\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("[model[0].ny]") && Catch::Contains("1 rows"));
  std::ofstream(job) << head << "nu = [[1, 1], [1, 1, 1]]\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("[model[0].nu]") && Catch::Contains("'x2' has 3 entries"));
  std::ofstream(job) << head << "ny = { x1 = [1, 1], x3 = [1, 1] }\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("x3") && Catch::Contains("not an output"));
  std::ofstream(job) << head << "ny = { x1 = [1, 1] }\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("no row for output 'x2'"));
}

}  // namespace
}  // namespace derrick::app
