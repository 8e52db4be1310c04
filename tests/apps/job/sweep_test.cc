// [sweep]: each case is the job with its values set as --set sets them, so a case's collected
// numbers equal a plain run with those overrides; the order of the cases and their numbers do not
// depend on the threads; bad input in any case is bad input of the sweep, and nothing is written.

#include "job/sweep.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "derrick/input_error.h"
#include "simulate/simulate_job.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

const std::string kJob = R"(name = "sweep_test"
[rig]
preset = "field"
pipes = 100
[plant]
type = "torsional"
sections = 2
[simulation]
dt = 1e-4
duration = 0.05
sample_time = 1e-3
log_interval = 1e-3
[scenario]
rotary_speed_reference = "6 rpm"
[controller.top_drive]
type = "pi"
kp = 2.0e4
ki = 2.0e5
)";

RunOptions Quiet(const fs::path& out, int threads) {
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = out;
  o.threads = threads;
  return o;
}

TEST_CASE("a sweep's cases equal plain runs with the same overrides, whatever the threads", "[app][sweep]") {
  testing::TempDir tmp;
  const std::string sweep = kJob + R"([sweep]
grid = { "controller.top_drive.kp" = [1.0e4, 3.0e4], "rig.pipes" = [50, 150] }
collect = ["cases.0.rotary_loop.ise"]
)";
  const JobFile job = JobFile::Parse(sweep, tmp.path() / "s.toml");
  // A path that no case's summary.json has is a typo: refused at collect, nothing written.
  std::string typo = sweep;
  typo.replace(typo.find("rotary_loop.ise"), 15, "no_such_figure");
  CHECK_THROWS_WITH(RunSweep(JobFile::Parse(typo, tmp.path() / "t.toml"), "simulate", RunSimulateJob,
                             Quiet(tmp.path() / "typo", 1)),
                    Catch::Contains("[sweep.collect]") && Catch::Contains("'cases.0.no_such_figure' is in no case's summary.json"));
  CHECK_FALSE(fs::exists(tmp.path() / "typo"));
  nlohmann::json one, two;
  REQUIRE(RunSweep(job, "simulate", RunSimulateJob, Quiet(tmp.path() / "s1", 1), &one) == kExitOk);
  REQUIRE(RunSweep(job, "simulate", RunSimulateJob, Quiet(tmp.path() / "s2", 2), &two) == kExitOk);
  const nlohmann::json& cases = one["sweep"]["cases"];
  REQUIRE(cases.size() == 4);
  CHECK(cases == two["sweep"]["cases"]);
  CHECK(fs::exists(tmp.path() / "s1" / "sweep.csv"));
  // The grid's order: the last key fastest. Case 1 is kp = 1e4 with 150 pipes.
  CHECK(cases[1]["values"]["rig.pipes"] == "150");

  JobFile plain = JobFile::Parse(kJob, tmp.path() / "p.toml");
  plain.Override("controller.top_drive.kp=1.0e4");
  plain.Override("rig.pipes=150");
  nlohmann::json p;
  REQUIRE(RunSimulateJob(plain, Quiet(tmp.path() / "p", 1), &p) == kExitOk);
  CHECK(cases[1]["collected"]["cases.0.rotary_loop.ise"].get<double>() == p["cases"][0]["rotary_loop"]["ise"].get<double>());
  CHECK(cases[0]["collected"]["cases.0.rotary_loop.ise"] != cases[1]["collected"]["cases.0.rotary_loop.ise"]);
}

TEST_CASE("a sweep case with bad input makes the sweep bad input, naming the case, and writes nothing", "[app][sweep]") {
  testing::TempDir tmp;
  const std::string sweep = kJob + R"([sweep]
list = { "simulation.duration" = [0.05, -1.0] }
collect = ["cases.0.rotary_loop.ise"]
)";
  const JobFile job = JobFile::Parse(sweep, tmp.path() / "s.toml");
  CHECK_THROWS_WITH(RunSweep(job, "simulate", RunSimulateJob, Quiet(tmp.path() / "out", 2)),
                    Catch::Contains("case 1 (simulation.duration=-1)") && Catch::Contains("[simulation.duration]"));
  CHECK_FALSE(fs::exists(tmp.path() / "out"));

  const std::string uneven = kJob + R"([sweep]
list = { "simulation.duration" = [0.05, 0.06], "rig.pipes" = [50] }
collect = ["cases.0.rotary_loop.ise"]
)";
  CHECK_THROWS_WITH(RunSweep(JobFile::Parse(uneven, tmp.path() / "u.toml"), "simulate", RunSimulateJob,
                             Quiet(tmp.path() / "out", 1)),
                    Catch::Contains("a list takes as many of each"));
}

TEST_CASE("a swept key with a space at a part's end, or swept twice, is refused (the cases ran the other value)",
          "[app][sweep]") {
  testing::TempDir tmp;
  const std::string spaced = kJob + R"([sweep]
list = { "controller.top_drive.kp" = [1.0e4, 2.0e4], "controller.top_drive.kp " = [5.0e4, 6.0e4] }
collect = ["cases.0.rotary_loop.ise"]
)";
  CHECK_THROWS_WITH(RunSweep(JobFile::Parse(spaced, tmp.path() / "s.toml"), "simulate", RunSimulateJob,
                             Quiet(tmp.path() / "out", 1)),
                    Catch::Contains("the swept key 'controller.top_drive.kp ' has a part that is empty or starts or ends with a space"));
  const std::string twice = kJob + R"([sweep]
collect = ["cases.0.rotary_loop.ise"]
[sweep.list]
"controller.top_drive.kp" = [1.0e4, 2.0e4]
controller.top_drive.kp = [5.0e4, 6.0e4]
)";
  // toml++ itself may refuse the second definition; either way the job is bad input.
  CHECK_THROWS_AS(RunSweep(JobFile::Parse(twice, tmp.path() / "t.toml"), "simulate", RunSimulateJob,
                           Quiet(tmp.path() / "out", 1)),
                  InputError);
  CHECK_FALSE(fs::exists(tmp.path() / "out"));
}

TEST_CASE("a file a sweep case sets is relative to the job file, as the job's own files are", "[app][sweep]") {
  testing::TempDir tmp;
  fs::create_directories(tmp.path() / "jobs" / "data");
  {
    std::ofstream(tmp.path() / "jobs" / "data" / "rpm.csv") << "time [s],rpm [rpm]\n0,6\n1,6\n";
  }
  std::string sweep = kJob + R"([sweep]
list = { "scenario.rotary_speed_reference.file" = ["data/rpm.csv"] }
collect = ["cases.0.rotary_loop.ise"]
)";
  const std::string constant = "rotary_speed_reference = \"6 rpm\"";
  sweep.replace(sweep.find(constant), constant.size(),
                "rotary_speed_reference = { type = \"csv\", file = \"none.csv\", time_column = \"time\", value_column = \"rpm\" }");
  // Run from elsewhere: the working directory has no data/rpm.csv.
  nlohmann::json summary;
  CHECK(RunSweep(JobFile::Parse(sweep, tmp.path() / "jobs" / "s.toml"), "simulate", RunSimulateJob,
                 Quiet(tmp.path() / "out", 1), &summary) == kExitOk);
}

}  // namespace
}  // namespace derrick::app
