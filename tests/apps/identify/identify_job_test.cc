// `derrick identify` end to end: a transfer function fitted to a generated prototype log, written
// to models.json, and loaded as the design plant of a loop-shaping controller in a simulate job.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <variant>

#include <nlohmann/json.hpp>

#include "apps/docs/doc_text.h"
#include "apps/support/temp_dir.h"
#include "apps/support/quiet_run.h"
#include "job/run_options.h"
#include "derrick/input_error.h"
#include "derrick/identification/duffing_oscillator.h"
#include "identify/identify_job.h"
#include "job/model_json.h"
#include "job/job_table.h"
#include "job/controller_spec.h"
#include "simulate/simulate_job.h"
#include "skip.h"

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
  const lti::TransferFunction g = ContinuousModelFromFile(models.string(), "oe22", LoopKind::kVertical);
  CHECK(g.denominator().size() == 3);
  CHECK_THROWS_AS(ContinuousModelFromFile(models.string(), "no_such_model", LoopKind::kVertical), InputError);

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

  // The same model as the plant of a simulate job: its output must be the OE recursion of the
  // coefficients in models.json, computed here independently.
  const std::string plant_job = "name = \"oe_plant\"\n[plant]\ntype = \"identified\"\nmodel_file = \"id/models.json\"\n"
                                "model = \"oe22\"\n[simulation]\nduration = 2.0\n[scenario]\n"
                                "input = { type = \"step\", time = 0.1, after = 0.004 }\n";
  so.out_dir = tmp.path() / "plant";
  nlohmann::json pj;
  REQUIRE(RunSimulateJob(JobFile::Parse(plant_job, tmp.path() / "plant.toml"), so, &pj) == kExitOk);
  const nlohmann::json file = nlohmann::json::parse(std::ifstream(models));
  const nlohmann::json& d = file["derrick_models"][0]["discrete"];
  const std::vector<double> b = d["b"], f = d["f"];
  const double ts = file["derrick_models"][0]["sample_time_s"], offset = d["offset"];
  std::vector<double> x;
  for (int k = 0; k * ts <= 2.0 + 1e-9; ++k) {
    double v = 0.0;
    for (int j = 0; j < 2; ++j) {
      if (k - 1 - j >= 0 && (k - 1 - j) * ts >= 0.1 - 1e-12) v += b[j] * 0.004;  // nk = 1
    }
    for (int i = 1; i <= 2; ++i) {
      if (k - i >= 0) v -= f[i - 1] * x[k - i];
    }
    x.push_back(v);
  }
  CHECK(pj["samples"].get<size_t>() == x.size());
  CHECK(pj["output"]["final"].get<double>() == Approx(x.back() + offset).epsilon(1e-9));
  CHECK(pj["output"]["unit"] == "m/s");
  const std::string missing = plant_job.substr(0, plant_job.find("model = ")) + "model = \"nope\"\n" +
                              plant_job.substr(plant_job.find("[simulation]"));
  CHECK_THROWS_AS(RunSimulateJob(JobFile::Parse(missing, tmp.path() / "missing.toml"), so), InputError);
  CHECK_FALSE(fs::exists(tmp.path() / "missing"));
}

TEST_CASE("Block-oriented models survive models.json: written, read back, simulated alike", "[identify][app]") {
  namespace id = identification;
  id::HammersteinWienerModel hw;
  hw.input = id::Nonlinearity::PiecewiseLinear({-1.0, 0.0, 1.0});
  hw.input_params = {-0.8, 0.1, 1.2};
  hw.orders = {2, 2, 1};
  hw.oe_params = {0.12, 0.08, -1.5, 0.7};
  hw.output = id::Nonlinearity::SigmoidNetwork(2, -1.0, 1.0);
  hw.output_params = {0.1, 0.9, 0.5, 2.0, 0.1, -0.3, 1.5, -0.2};
  hw.sample_time = 0.02;
  id::WienerHammersteinModel wh;
  wh.first_orders = {1, 1, 1};
  wh.first_params = {0.3, -0.7};
  wh.nonlinearity = id::Nonlinearity::Saturation(-1.0, 1.0);
  wh.nonlinearity_params = {-0.5, 0.6};
  wh.second_orders = {2, 1, 0};
  wh.second_params = {1.0, 0.6, -0.2};
  wh.sample_time = 0.02;
  TempDir tmp;
  const fs::path file = tmp.path() / "models.json";
  {
    nlohmann::json all = nlohmann::json::array();
    all.push_back(ModelEntryJson({"hw", hw, {"torque", "N.m"}, {"speed", "m/s"}}));
    all.push_back(ModelEntryJson({"wh", wh, {"torque", "N.m"}, {"speed", "m/s"}}));
    std::ofstream(file) << nlohmann::json{{"derrick_models", all}}.dump();
  }
  std::vector<double> u(300);
  for (size_t t = 0; t < u.size(); ++t) u[t] = std::sin(0.05 * static_cast<double>(t)) * 1.3;
  const IdentifiedModelEntry hw_back = ReadIdentifiedModel(file, "hw"), wh_back = ReadIdentifiedModel(file, "wh");
  CHECK(hw_back.input.unit == "N.m");
  CHECK(SimulateIdentified(hw_back.model, u) == SimulateIdentified(hw, u));
  CHECK(SimulateIdentified(wh_back.model, u) == SimulateIdentified(wh, u));
  CHECK_THROWS_AS(ReadIdentifiedModel(file, "nope"), InputError);
  // A hand-edited entry with a parameter missing names the field.
  nlohmann::json broken = nlohmann::json::parse(std::ifstream(file));
  broken["derrick_models"][0]["linear"].erase("f");
  std::ofstream(file) << broken.dump();
  CHECK_THROWS_WITH(ReadIdentifiedModel(file, "hw"), Catch::Contains("linear") && Catch::Contains("\"f\""));
}

TEST_CASE("The cascaded-tanks example follows the benchmark protocol and beats the LTI reference",
          "[identify][app][shared_data]") {
  const fs::path example = fs::path(DERRICK_SOURCE_DIR) / "examples" / "cascaded_tanks.toml";
  const fs::path data = fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "cascaded_tanks" / "dataBenchmark.csv";
  if (!fs::exists(data)) {
    DERRICK_SKIP(data << " is absent (shared data folder missing)");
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
      if (e["role"] != "validation" || e.contains("diverged_at_s")) continue;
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
  // Issue 17's required target: a NARX beats the published polynomial NARX (0.413 V) on the test
  // record, with its lag chosen on the estimation record alone.
  int lag_fits = 0;
  for (const auto& m : summary["models"]) {
    if (m["name"] != "narx_lags") continue;
    ++lag_fits;
    REQUIRE(m.contains("order_selection"));
    for (const auto& e : m["experiments"]) {
      if (e["role"] == "validation") CHECK(e["rms_error"].get<double>() < 0.413);
    }
  }
  CHECK(lag_fits == 1);
  // Each NARX fit draws its selection: the criterion against the number of terms.
  const std::vector<std::string> plots = summary["plots"];
  CHECK(std::find(plots.begin(), plots.end(), "term_selection_narx_frols.png") != plots.end());
  // docs/identification.md's table quotes the NARX and PNLSS test RMS as this run gives them.
  const std::string doc = testing::RepositoryText("docs/identification.md");
  for (const auto& m : summary["models"]) {
    const std::string name = m["name"];
    if (name.rfind("narx", 0) != 0 && name.rfind("pnlss", 0) != 0) continue;
    for (const auto& e : m["experiments"]) {
      if (e["role"] != "validation" || !e["rms_error"].is_number()) continue;
      char quoted[32];
      std::snprintf(quoted, sizeof quoted, "| %.3f |", e["rms_error"].get<double>());
      INFO(name << ": " << quoted);
      CHECK(doc.find(quoted) != std::string::npos);
    }
  }
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// Issue 16, item 7: the estimation record is re-simulated from the state fitted with the model, so
// its reported RMS is the fit's own cost; models.json keeps that state; every start is listed.
TEST_CASE("identify reports the estimation fit from the model's own fitted state, and every start",
          "[identify][app]") {
  testing::TempDir tmp;
  const std::string data = (std::filesystem::path(DERRICK_SOURCE_DIR) / "tests/job_corpus/data/identify_log.csv").string();
  const std::string job = R"job(name = "own_state"
[identify]
init_samples = 5
fit_skip = 5
initial_state = "estimate"
starts = 3
max_iterations = 50
[[experiment]]
name = "est"
file = ")job" + data + R"job("
index_column = "time"
input = "torque"
output = "speed"
detrend = "mean"
[[model]]
name = "hw"
type = "hw"
input = "pwlinear(4)"
output = "unitgain"
nb = 2
nf = 2
nk = 1
)job";
  RunOptions o = testing::QuietInto(tmp.path() / "out");
  nlohmann::json s;
  REQUIRE(RunIdentifyJob(JobFile::Parse(job, tmp.path() / "j.toml"), o, &s) != kExitBadInput);
  const nlohmann::json& m = s["models"][0];
  const nlohmann::json& e = m["experiments"][0];
  CHECK(e["initial_state_from"] == "fitted with the model");
  const double n = 300 - 5;  // the log's rows after fit_skip (= init_samples, where the fit's cost starts)
  CHECK(e["rms_error"].get<double>() * e["rms_error"].get<double>() * n ==
        Approx(m["cost_sum_squared_error"].get<double>()).epsilon(1e-9));
  CHECK(m["starts"].size() == 3);
  std::ifstream in(o.out_dir / "models.json");
  nlohmann::json models;
  in >> models;
  REQUIRE(models["derrick_models"][0].contains("initial_states"));
  CHECK(models["derrick_models"][0]["initial_states"][0]["state"] == e["initial_state"]);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// A NARX model end to end: identify picks its terms and fits it on a Duffing record, reports the
// selection, writes models.json; the entry read back simulates exactly as the fit did, and a
// simulate job runs it as a plant.
TEST_CASE("identify fits a NARX model, models.json carries its terms, and simulate runs it", "[identify][app][narx]") {
  namespace id = identification;
  testing::TempDir tmp;
  id::DuffingSpec spec;
  spec.samples = 1500;
  spec.noise = 0.005;
  const id::DuffingRecord rec = id::SimulateDuffing(spec);
  {
    std::ofstream csv(tmp.path() / "duffing.csv");
    csv << "force,x\n";
    csv.precision(17);
    for (int t = 0; t < spec.samples; ++t) csv << rec.u[t] << "," << rec.y[t] << "\n";
  }
  const fs::path job = tmp.path() / "narx.toml";
  std::ofstream(job) << R"(name = "duffing_narx"
[identify]
starts = 1
[[experiment]]
name = "est"
role = "estimation"
file = "duffing.csv"
sample_time = 0.1
input = "force"
output = "x"
units = { force = "N", x = "m" }
[[model]]
name = "narx"
type = "narx"
ny = 2
nu = 2
nk = 1
degree = 3
max_terms = 12
)";
  RunOptions o = testing::QuietInto(tmp.path() / "id");
  nlohmann::json s;
  REQUIRE(RunIdentifyJob(JobFile::Load(job), o, &s) == kExitOk);
  const nlohmann::json& m = s["models"][0];
  CHECK(m["structure"] == "NARX ny=2 nu=2 nk=1 degree 3");
  const nlohmann::json& sel = m["term_selection"];
  CHECK(sel["candidates"] == 35);
  CHECK(sel["kept_terms"].get<int>() >= 3);
  CHECK(sel["steps"][0].contains("error_reduction_ratio"));
  CHECK(m["experiments"][0]["fit_percent"].get<double>() > 95.0);

  const IdentifiedModelEntry back = ReadIdentifiedModel(o.out_dir / "models.json", "narx");
  REQUIRE(std::holds_alternative<id::NarxModel>(back.model));
  CHECK(back.input.unit == "N");
  CHECK(std::get<id::NarxModel>(back.model).terms.size() == sel["kept_terms"].get<size_t>());
  // The fit's own cost, reproduced from the file (the fit runs from rest: initial_state = "zero").
  const std::vector<double> y_hat = SimulateIdentified(back.model, rec.u);
  double cost = 0.0;
  for (int t = 0; t < spec.samples; ++t) cost += (rec.y[t] - y_hat[t]) * (rec.y[t] - y_hat[t]);
  CHECK(cost == Approx(m["cost_sum_squared_error"].get<double>()).epsilon(1e-9));

  const fs::path sim = tmp.path() / "sim.toml";
  std::ofstream(sim) << "name = \"narx_plant\"\n[plant]\ntype = \"identified\"\nmodel_file = \"id/models.json\"\nmodel = \"narx\"\n"
                        "[simulation]\nduration = 20.0\n[scenario]\ninput = { type = \"sine\", amplitude = 1.0, frequency = 0.2, unit = \"N\" }\n";
  RunOptions so = o;
  so.out_dir = tmp.path() / "sim";
  nlohmann::json ss;
  REQUIRE(RunSimulateJob(JobFile::Load(sim), so, &ss) == kExitOk);
  CHECK(fs::exists(so.out_dir / "summary.json"));

  // A NARX key out of range names its line.
  std::ofstream(job, std::ios::app) << "err_tolerance = 2.0\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("err_tolerance") && Catch::Contains("(0, 0.5]"));
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// A two-input, two-output record written as a CSV, identified by a state-space model through
// inputs = [...] and outputs = [...]; models.json carries it whole, and a single-channel model
// on the same experiment is refused with the reason.
TEST_CASE("identify fits a MIMO state-space model and refuses a single-channel one on MIMO data", "[identify][app][nlss]") {
  namespace id = identification;
  testing::TempDir tmp;
  const int n = 1200;
  {
    std::ofstream csv(tmp.path() / "mimo.csv");
    csv << "time [s],u1 [N],u2 [N],y1 [m],y2 [m]\n";
    csv.precision(17);
    double x1 = 0, x2 = 0;
    for (int t = 0; t < n; ++t) {
      const double u1 = std::sin(0.05 * t) + 0.5 * std::sin(0.31 * t), u2 = std::cos(0.021 * t) + 0.4 * std::sin(0.17 * t + 1);
      csv << 0.1 * t << "," << u1 << "," << u2 << "," << x1 << "," << x2 << "\n";
      const double n1 = 0.8 * x1 + 0.3 * u1 + 0.1 * u2, n2 = 0.6 * x2 + 0.05 * x1 + 0.4 * u2;
      x1 = n1, x2 = n2;
    }
  }
  const std::string experiment = R"([[experiment]]
name = "est"
file = "mimo.csv"
index_column = "time"
inputs = ["u1", "u2"]
outputs = ["y1", "y2"]
)";
  const fs::path job = tmp.path() / "mimo.toml";
  std::ofstream(job) << "name = \"mimo\"\n" << experiment
                     << "[[model]]\nname = \"ss\"\ntype = \"nlss\"\nstates = 2\nstate_degree = 1\noutput_degree = 1\n";
  RunOptions o = testing::QuietInto(tmp.path() / "id");
  nlohmann::json s;
  REQUIRE(RunIdentifyJob(JobFile::Load(job), o, &s) == kExitOk);
  const nlohmann::json& outputs = s["models"][0]["experiments"][0]["outputs"];
  REQUIRE(outputs.size() == 2);
  for (const nlohmann::json& out : outputs) CHECK(out["fit_percent"].get<double>() > 99.0);  // the system is in the class
  const IdentifiedModelEntry back = ReadIdentifiedModel(o.out_dir / "models.json", "ss");
  REQUIRE(std::holds_alternative<id::NonlinearStateSpaceModel>(back.model));
  const auto& m = std::get<id::NonlinearStateSpaceModel>(back.model);
  CHECK(m.inputs == 2);
  CHECK(m.outputs == 2);
  REQUIRE(back.outputs.size() == 2);
  CHECK(back.outputs[1].name == "y2");
  CHECK(back.outputs[1].unit == "m");
  // A single-input single-output simulation of a 2 x 2 model is refused with the reason.
  CHECK_THROWS_WITH(SimulateIdentified(back.model, std::vector<double>(10, 0.0)), Catch::Contains("2 inputs and 2 outputs"));

  std::ofstream(job) << "name = \"mimo\"\n" << experiment << "[[model]]\nname = \"oe\"\ntype = \"oe\"\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o),
                    Catch::Contains("model 'oe'") && Catch::Contains("2 inputs and 2 outputs") && Catch::Contains("nlss"));
  std::ofstream(job) << "name = \"mimo\"\n" << experiment
                     << "[[model]]\nname = \"ss\"\ntype = \"nlss\"\nstates = 3\n";
  CHECK_THROWS_WITH(RunIdentifyJob(JobFile::Load(job), o), Catch::Contains("states") && Catch::Contains("multiple of the outputs"));
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

// A FROLS selection whose one-step model diverges in free run (found on the cascaded tanks: ny = nu
// = 1, degree 3, AIC) is shrunk to the largest nested model that simulates, and the job goes on.
TEST_CASE("A NARX selection that diverges in free run is shrunk to its largest simulable nested model",
          "[identify][app][narx][shared_data]") {
  const fs::path data = fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "cascaded_tanks" / "dataBenchmark.csv";
  if (!fs::exists(data)) {
    DERRICK_SKIP(data << " is absent (shared data folder missing)");
  }
  testing::TempDir tmp;
  const fs::path job = tmp.path() / "tanks_narx.toml";
  std::ofstream(job) << "name = \"tanks_narx\"\n[identify]\ninit_samples = 5\nstarts = 1\nmax_iterations = 50\n"
                        "initial_state = \"estimate\"\n[[experiment]]\nname = \"fit\"\nfile = \""
                     << data.string()
                     << "\"\nsample_time = 4.0\ninput = \"uEst\"\noutput = \"yEst\"\nunits = { uEst = \"V\", yEst = \"V\" }\n"
                        "rows = [0, 767]\n[[model]]\nname = \"narx\"\ntype = \"narx\"\nny = 1\nnu = 1\ndegree = 3\n"
                        "max_terms = 10\ncriterion = \"aic\"\n";
  RunOptions o = testing::QuietInto(tmp.path() / "out");
  nlohmann::json s;
  REQUIRE(RunIdentifyJob(JobFile::Load(job), o, &s) == kExitOk);
  const nlohmann::json& m = s["models"][0];
  INFO(m["termination"].get<std::string>());
  CHECK(m["termination"].get<std::string>().find("diverged in free run, the first") != std::string::npos);
  CHECK(m["cost_sum_squared_error"].is_number());
  CHECK(m["experiments"][0]["fit_percent"].get<double>() > 50.0);
}

}  // namespace
}  // namespace derrick::app
