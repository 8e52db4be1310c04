// The identify → simulate chain of the examples, run as a user who is not in the repository root
// and gives --out: the producer writes where it is told, and the consumer is told with --set.

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "apps/support/temp_dir.h"
#include "derrick/input_error.h"
#include "identify/identify_job.h"
#include "job/job_table.h"
#include "job/run_options.h"
#include "simulate/simulate_job.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

TEST_CASE("examples/simulate_identified_prototype.toml chains to an identify run with any --out through --set",
          "[simulate][identify][app]") {
  testing::TempDir tmp;
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = tmp.path() / "elsewhere" / "id";
  const fs::path examples = fs::path(DERRICK_SOURCE_DIR) / "examples";
  REQUIRE(RunIdentifyJob(JobFile::Load(examples / "identify_prototype.toml"), o) == kExitOk);

  JobFile job = JobFile::Load(examples / "simulate_identified_prototype.toml");
  RunOptions so = o;
  so.out_dir = tmp.path() / "sim";
  // Without the override the job looks next to itself (../out/), where nothing was written.
  if (!fs::exists(examples / ".." / "out" / "identify_prototype" / "models.json")) {
    CHECK_THROWS_WITH(RunSimulateJob(job, so), Catch::Contains("--set <this key>=DIR/models.json"));
  }
  job.Override("plant.model_file=" + (o.out_dir / "models.json").string());
  nlohmann::json summary;
  REQUIRE(RunSimulateJob(job, so, &summary) == kExitOk);
  CHECK(summary["plant"]["model_file"] == (o.out_dir / "models.json").string());
  CHECK(summary["overrides"].size() == 1);
  CHECK(fs::exists(so.out_dir / "timeseries.csv"));
}

}  // namespace
}  // namespace derrick::app
