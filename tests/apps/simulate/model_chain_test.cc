// The identify → simulate chain of the examples, run as a user who is not in the repository root
// and gives --out: the producer writes where it is told, and the consumer is told with --set.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/docs/doc_text.h"
#include "apps/support/temp_dir.h"
#include "apps/support/quiet_run.h"
#include "derrick/input_error.h"
#include "identify/identify_job.h"
#include "job/job_table.h"
#include "job/run_options.h"
#include "simulate/simulate_job.h"
#include "tune/tune_job.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

// examples/simulate_identified_prototype.toml chains to an identify run written anywhere (`id`, a
// foreign --out) through --set, and without it says so.
void CheckSimulateChainsThroughSet(const testing::TempDir& tmp, const RunOptions& id) {
  // The job read as if it lay in an empty folder, so its default ../out/ holds nothing whatever
  // this working copy's out/ holds.
  JobFile job = JobFile::Parse(testing::RepositoryText("examples/simulate_identified_prototype.toml"),
                               tmp.path() / "examples" / "simulate_identified_prototype.toml");
  RunOptions so = id;
  so.out_dir = tmp.path() / "sim_identified";
  // Without the override the job looks next to itself (../out/), where nothing was written.
  CHECK_THROWS_WITH(RunSimulateJob(job, so), Catch::Contains("--set <this key>=DIR/models.json"));
  job.Override("plant.model_file=" + (id.out_dir / "models.json").string());
  nlohmann::json summary;
  REQUIRE(RunSimulateJob(job, so, &summary) == kExitOk);
  CHECK(summary["plant"]["model_file"] == (id.out_dir / "models.json").string());
  CHECK(summary["overrides"].size() == 1);
  CHECK(fs::exists(so.out_dir / "timeseries.csv"));
}

// One identification serves every step (it is the costly part, minutes under a sanitizer).
TEST_CASE("the chapter-10 chain: identify into any --out, simulate the identified model through --set, tune on it with the rig check, simulate the tuned loop on it",
          "[simulate][tune][identify][app]") {
  testing::TempDir tmp;
  RunOptions o = testing::QuietInto(tmp.path() / "elsewhere" / "id");
  const fs::path examples = fs::path(DERRICK_SOURCE_DIR) / "examples";
  nlohmann::json is;
  REQUIRE(RunIdentifyJob(JobFile::Load(examples / "identify_prototype.toml"), o, &is) == kExitOk);
  const std::string models = (o.out_dir / "models.json").string();
  CheckSimulateChainsThroughSet(tmp, o);
  // docs/identification.md quotes the ranges of the validation fits, per model family and case.
  {
    const std::string doc = testing::RepositoryText("docs/identification.md");
    auto range = [&](const std::string& family, const std::string& group, const std::string& role) {
      double lo = 1e300, hi = -1e300;
      for (const nlohmann::json& m : is["models"]) {
        if (m["group"] != group || m["model"].get<std::string>().rfind(family, 0) != 0) continue;
        for (const nlohmann::json& e : m["experiments"]) {
          if (e["role"] != role) continue;
          lo = std::min(lo, e["fit_percent"].get<double>());
          hi = std::max(hi, e["fit_percent"].get<double>());
        }
      }
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f–%.1f %%", lo, hi);
      return std::string(buf);
    };
    for (const std::string& quoted : {range("STF", "case1", "validation"), range("SHW", "case1", "validation"),
                                      range("SHW", "case1", "estimation"), range("ISTF", "case2", "validation"),
                                      range("STF", "case2", "validation"), range("SHW", "case2", "validation")}) {
      INFO("docs/identification.md: " << quoted);
      CHECK(doc.find(quoted) != std::string::npos);
    }
  }

  // Issue 18's target for case 2 (the open loop): the transfer functions with the integrator held
  // fit the validation record at 90 % or better.
  int integrating_fits = 0;
  for (const nlohmann::json& m : is["models"]) {
    if (m["group"] != "case2" || m["model"].get<std::string>().rfind("ISTF", 0) != 0) continue;
    ++integrating_fits;
    for (const nlohmann::json& e : m["experiments"]) {
      INFO(m["name"].get<std::string>() << " on " << e["experiment"].get<std::string>());
      CHECK(e["fit_percent"].get<double>() >= 90.0);
    }
  }
  CHECK(integrating_fits == 4);  // ISTF1-ISTF4, on case 2 only

  // Tune on a model of models.json, then close the tuned loop around it: each example job with this
  // run's models, into its own folder.
  const auto tune_on = [&](const char* example, const char* folder, nlohmann::json* summary,
                           const std::vector<std::string>& overrides = {}, int exit_code = kExitOk) {
    JobFile job = JobFile::Load(examples / example);
    job.Override("plant.model_file=" + models);
    for (const std::string& o : overrides) job.Override(o);
    RunOptions run = o;
    run.out_dir = tmp.path() / folder;
    REQUIRE(RunTuneJob(job, run, summary) == exit_code);
    return run;
  };
  const auto simulate_tuned = [&](const char* example, const RunOptions& tuned, const char* folder,
                                  nlohmann::json* summary) {
    JobFile job = JobFile::Load(examples / example);
    job.Override("plant.model_file=" + models);
    job.Override("controller.from=" + (tuned.out_dir / "tuned.toml").string());
    RunOptions run = o;
    run.out_dir = tmp.path() / folder;
    REQUIRE(RunSimulateJob(job, run, summary) == kExitOk);
  };

  nlohmann::json ts;
  const RunOptions to = tune_on("tune_prototype_on_identified.toml", "tune", &ts);
  const nlohmann::json& sc = ts["scenarios"][0];
  CHECK(sc["after"]["ise_(m/s)^2.s"].get<double>() < sc["before"]["ise_(m/s)^2.s"].get<double>());
  // The same gains on derrick's prototype model: a different plant, so a different ISE, but the
  // loop must hold (finite, the same order of magnitude: the identified model is a fair one).
  const double on_model = ts["rig_check"]["scenarios"][0]["identified"]["ise_(m/s)^2.s"];
  const double on_rig = ts["rig_check"]["scenarios"][0]["rig"]["ise_(m/s)^2.s"];
  // The tuned gains given as the start of a second tune job: its "before" is an independent
  // simulation of the tuned loop on the identified model, which the rig check's must equal.
  std::string tuned_start = "parameter=[";
  for (const nlohmann::json& p : ts["gain_sets"][0]["parameters"]) {
    char value[40];
    std::snprintf(value, sizeof value, "%.17g", p["final"].get<double>());
    tuned_start += "{name = \"" + p["name"].get<std::string>() + "\", initial = " + value + "},";
  }
  tuned_start.back() = ']';
  nlohmann::json again;
  // (One iteration is the iteration limit: exit 1, the job's "not converged".)
  tune_on("tune_prototype_on_identified.toml", "tune_again", &again, {tuned_start, "tune.max_iterations=1"},
          kExitJobFailed);
  CHECK(again["scenarios"][0]["before"]["ise_(m/s)^2.s"].get<double>() ==
        Approx(sc["after"]["ise_(m/s)^2.s"].get<double>()).epsilon(1e-9));
  CHECK(on_model == Approx(again["scenarios"][0]["before"]["ise_(m/s)^2.s"].get<double>()).epsilon(1e-9));
  CHECK(std::isfinite(on_rig));
  CHECK(on_rig != on_model);
  CHECK(on_rig < 10.0 * on_model);
  // The README and docs/tuning.md quote these numbers.
  for (const char* doc : {"README.md", "docs/tuning.md"}) {
    const std::string text = testing::RepositoryText(doc);
    for (double v : {sc["before"]["ise_(m/s)^2.s"].get<double>(), on_model, on_rig}) {
      INFO(doc << ": " << testing::DocNumber(v));
      CHECK(text.find(testing::DocNumber(v)) != std::string::npos);
    }
  }

  nlohmann::json ss;
  simulate_tuned("simulate_prototype_on_identified.toml", to, "sim", &ss);
  CHECK(ss["plant"] == "identified");
  CHECK(ss["cases"][0]["drawworks_controller"] == "CPID");
  // The tuned loop follows the ±8 ft/min programme: its RMS error is a small part of the speed.
  CHECK(ss["cases"][0]["hoist_loop"]["rmse"].get<double>() < 0.05 * 8.0 * 0.3048 / 60.0);

  // The same two steps on the nonlinear model SHW1 (Hammerstein-Wiener, 50 Hz), which runs at its
  // own sample time (model::SampledSpeedPlant; issue 17, item 5).
  nlohmann::json hts;
  const RunOptions hto = tune_on("tune_prototype_on_identified_hw.toml", "tune_hw", &hts);
  CHECK(hts["plant"]["sample_time_s"] == 0.02);
  const nlohmann::json& hsc = hts["scenarios"][0];
  CHECK(hsc["after"]["ise_(m/s)^2.s"].get<double>() < hsc["before"]["ise_(m/s)^2.s"].get<double>());
  // A step the model sees one 20-ms sample late: the ISE cannot go below 0.04064² · 0.02 per
  // sample of delay (nk = 1), whatever the gains.
  CHECK(hsc["after"]["ise_(m/s)^2.s"].get<double>() > 0.04064 * 0.04064 * 0.02);
  const double hw_on_rig = hts["rig_check"]["scenarios"][0]["rig"]["ise_(m/s)^2.s"];
  CHECK(std::isfinite(hw_on_rig));
  CHECK(hw_on_rig < 10.0 * hsc["after"]["ise_(m/s)^2.s"].get<double>());

  nlohmann::json hss;
  simulate_tuned("simulate_prototype_on_identified_hw.toml", hto, "sim_hw", &hss);
  CHECK(hss["identified_model"]["sample_time_s"] == 0.02);
  CHECK(hss["cases"][0]["hoist_loop"]["rmse"].get<double>() < 0.05 * 8.0 * 0.3048 / 60.0);
  // A model whose sample time is not a whole number of steps dt is refused (exit 2, located).
  JobFile off_grid = JobFile::Load(examples / "tune_prototype_on_identified_hw.toml");
  off_grid.Override("plant.model_file=" + models);
  off_grid.Override("tune.dt=0.0003");
  off_grid.Override("tune.sample_time=0.003");
  CHECK_THROWS_WITH(RunTuneJob(off_grid, hto), Catch::Contains("the model's sample time") && Catch::Contains("[plant"));
}

}  // namespace
}  // namespace derrick::app
