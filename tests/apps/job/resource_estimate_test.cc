// The up-front resource check of every job (issue 13, item 5): sizes parsed, the estimate of a tune
// job against its arithmetic, refusals that name the key and say what the job would need, and the
// limits raised from the job file and the command line.

#include <string>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/model/rig_params.h"
#include "job/job_table.h"
#include "job/resource_estimate.h"
#include "job/rig_spec.h"
#include "tune/tune_job.h"
#include "tune/tune_spec.h"

namespace derrick::app {
namespace {

TEST_CASE("ParseMemorySize reads binary and decimal units and refuses the rest", "[resources]") {
  CHECK(ParseMemorySize("16 GiB", "x") == 16.0 * 1024 * 1024 * 1024);
  CHECK(ParseMemorySize("512MiB", "x") == 512.0 * 1024 * 1024);
  CHECK(ParseMemorySize("3 GB", "x") == 3e9);
  CHECK(ParseMemorySize("2e9", "x") == 2e9);
  CHECK_THROWS_WITH(ParseMemorySize("16 GiBs", "--max-memory"), Catch::Contains("--max-memory"));
  CHECK_THROWS_AS(ParseMemorySize("-1 GiB", "x"), InputError);
  CHECK_THROWS_AS(ParseMemorySize("lots", "x"), InputError);
}

TEST_CASE("CheckResources refuses at the key that sets the largest part, and says what it would need",
          "[resources]") {
  ResourceEstimate e;
  e.Add("logged signals", 2e12, "job.toml:7:1: [simulation.log_interval]");
  e.Add("small", 1e3, "job.toml:3:1: [rig.pipes]");
  e.steps = 10;
  ResourceLimits limits;
  try {
    CheckResources(e, limits, "job.toml");
    FAIL("no refusal");
  } catch (const InputError& error) {
    const std::string m = error.what();
    CHECK(m.rfind("job.toml:7:1: [simulation.log_interval]: the job would need about 1.82 TiB", 0) == 0);
    CHECK_THAT(m, Catch::Contains("above the limit of 8 GiB") && Catch::Contains("--max-memory"));
    CHECK_THAT(m, !Catch::Contains("integration steps"));  // within its limit
  }
  limits.max_memory_bytes = 4e12;
  CHECK_NOTHROW(CheckResources(e, limits, "job.toml"));
  e.steps = 2e11;
  e.steps_where = "job.toml:9:1: [simulation.dt]";
  CHECK_THROWS_WITH(CheckResources(e, limits, "job.toml"),
                    Catch::StartsWith("job.toml:9:1: [simulation.dt]") && Catch::Contains("2e+11 integration steps"));
}

TEST_CASE("A tune job's estimate is its Jacobian, residuals and responses, and [resources] raises the limit",
          "[resources][tune]") {
  const JobFile job = JobFile::Load(std::string(DERRICK_SOURCE_DIR) + "/examples/tune_vertical_cpid.toml");
  const TuneSpec spec = ReadTuneSpec(job.root());
  const ResourceEstimate e = EstimateTuneResources(spec, 1, "here");
  // One 2-s scenario sampled at 1e-4 s: 20 001 residuals, 8 gains, 200 000 steps a simulation.
  const double rows = 20001;
  REQUIRE(e.allocations.size() == 3);
  CHECK(e.allocations[0].bytes == Approx(rows * 8 * 8.0));
  CHECK(e.allocations[1].bytes == Approx(rows * 8.0 * (1 + 5 * 1)));
  CHECK(e.allocations[2].bytes == Approx(rows * 4 * 8.0 * 6));
  // ⌈8/4⌉ Jet passes + 4 trials, at each of max_iterations + 1 evaluations.
  CHECK(e.steps == Approx(2e5 * (2 + 4) * (spec.options.max_iterations + 1)));
  // Every start runs the whole solve, and a polish adds its simulations to each.
  TuneSpec spread = spec;
  spread.starts = 10;
  spread.options.polish_evaluations = 200;
  CHECK(EstimateTuneResources(spread, 1, "here").steps ==
        Approx(10 * 2e5 * ((2 + 4) * (spec.options.max_iterations + 1) + 200)));

  const JobFile raised = JobFile::Parse("[resources]\nmax_memory = \"32 GiB\"\nmax_steps = 1e12\n", "r.toml");
  RunOptions options;
  ResourceLimits limits = ReadResourceLimits(raised.root(), options);
  CHECK(limits.max_memory_bytes == 32.0 * 1024 * 1024 * 1024);
  CHECK(limits.max_steps == 1e12);
  options.max_memory_bytes = 1e9;  // the command line wins
  limits = ReadResourceLimits(raised.root(), options);
  CHECK(limits.max_memory_bytes == 1e9);
  const JobFile bad = JobFile::Parse("[resources]\nmax_memory = \"many\"\n", "b.toml");
  CHECK_THROWS_WITH(ReadResourceLimits(bad.root(), RunOptions{}), Catch::Contains("b.toml:2:") && Catch::Contains("[resources.max_memory]"));
}

TEST_CASE("Pipe counts are whole numbers up to what the drawworks holds", "[resources][rig]") {
  const model::RigParams field = model::FieldRig();
  const double most = MaxHoldablePipes(field);
  // The bound is where the static drum torque crosses the limit: that count holds, one more does not.
  REQUIRE(most > 100);  // the thesis's 100-pipe jobs
  const JobFile job = JobFile::Parse("[rig]\npipes = 2.5\n", "p.toml");
  const JobTable rig = job.root().Table("rig");
  CHECK_THROWS_WITH(ReadPipeCount(rig, "pipes", 2.5, field), Catch::Contains("p.toml:2:") && Catch::Contains("whole number"));
  CHECK_NOTHROW(ReadPipeCount(rig, "pipes", most, field));
  CHECK_THROWS_WITH(ReadPipeCount(rig, "pipes", most + 1, field), Catch::Contains("more than the field rig's drawworks can hold"));
  model::RigParams stronger = field;
  stronger.drawworks_torque_max *= 2;
  CHECK(MaxHoldablePipes(stronger) > most);
}

}  // namespace
}  // namespace derrick::app
