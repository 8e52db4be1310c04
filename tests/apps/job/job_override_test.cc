// `--set key=value` (JobFile::Override): the value lands where the key says, typed as TOML or as a
// string, its errors name the assignment, and a file it names is relative to the working directory.

#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "job/job_table.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

const char* kJob = R"(name = "j"
[simulation]
duration = 10.0
[[experiment]]
file = "a.csv"
[[experiment]]
file = "b.csv"
)";

TEST_CASE("an override (--set) sets a number, creates tables, indexes arrays of tables and takes a bare word as a string",
          "[job][app]") {
  JobFile job = JobFile::Parse(kJob, "/jobs/j.toml");
  job.Override("simulation.duration=20");
  job.Override("scenario.input = {type = \"step\", after = 1.5}");
  job.Override("experiment.1.file=data/c.csv");
  job.Override("name = \"renamed\"");
  const JobTable root = job.root();
  CHECK(root.Table("simulation").Number("duration") == 20.0);
  CHECK(root.Table("scenario").Table("input").String("type") == "step");
  CHECK(root.Table("scenario").Table("input").Number("after") == 1.5);
  CHECK(root.String("name") == "renamed");
  CHECK(job.overrides().size() == 4);
  // The file the job names stays relative to the job; the one typed on the command line is taken
  // as typed (relative to the working directory).
  CHECK(root.TableArray("experiment")[0].InputFile("file") == fs::path("/jobs/a.csv"));
  CHECK(root.TableArray("experiment")[1].InputFile("file") == fs::path("data/c.csv"));
}

TEST_CASE("override (--set) errors name the assignment", "[job][app]") {
  JobFile job = JobFile::Parse(kJob, "/jobs/j.toml");
  CHECK_THROWS_WITH(job.Override("duration"), Catch::Contains("--set duration: expected key=value"));
  CHECK_THROWS_WITH(job.Override("experiment.2.file=x"), Catch::Contains("the array has 2 entries"));
  CHECK_THROWS_WITH(job.Override("simulation.duration.x=1"), Catch::Contains("is a number, not a table"));
  CHECK_THROWS_WITH(job.Override("a..b=1"), Catch::Contains("has an empty part"));
  // A table, array or quoted value that does not parse is a mistake in it, not a bare word.
  CHECK_THROWS_WITH(job.Override("scenario={a=1,a=2}"), Catch::Contains("the value is not valid TOML"));
  CHECK_THROWS_WITH(job.Override("scenario.x=[1, 2"), Catch::Contains("the value is not valid TOML"));
  job.Override("simulation.duration=abc");
  CHECK_THROWS_WITH(job.root().Table("simulation").Number("duration"),
                    Catch::Contains("(--set simulation.duration=abc): [simulation.duration] expected a number"));
  // A table the assignment creates is the assignment's too: its errors do not point into the file.
  job.Override("faults.emergency_button=0.5");
  CHECK_THROWS_WITH(job.root().Table("faults").Fail({}, "not here"),
                    Catch::Contains("(--set faults.emergency_button=0.5): [faults] not here"));
  job.Override("unknown.deeper.key=1");
  CHECK(job.root().Table("unknown").Table("deeper").Where("") ==
        "(--set unknown.deeper.key=1): [unknown.deeper]");
}

}  // namespace
}  // namespace derrick::app
