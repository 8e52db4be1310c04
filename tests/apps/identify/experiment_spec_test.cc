// The data a job names (apps/job/experiment_spec.h), as identify and fit-rop read it: the
// units map on every format (MAT files carry no units at all), columns whose unit derrick does not
// know kept until a job uses one, the index of a log as a column, and logs too short to use.

#include "job/experiment_spec.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <matio.h>

#include "apps/support/temp_dir.h"
#include "derrick/input_error.h"
#include "job/job_table.h"
#include "skip.h"

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using testing::TempDir;

// t (s), u and y, 20 rows, written with matio as MATLAB-compatible tools write them.
void WriteMat(const fs::path& path) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  REQUIRE(mat != nullptr);
  std::vector<double> t, u, y;
  for (int k = 0; k < 20; ++k) {
    t.push_back(0.5 * k);
    u.push_back(k / 5 % 2);
    y.push_back(2.0 * k);
  }
  for (auto [name, values] : {std::pair{"t", &t}, std::pair{"u", &u}, std::pair{"y", &y}}) {
    size_t dims[2] = {values->size(), 1};
    matvar_t* var = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values->data(), 0);
    REQUIRE(var != nullptr);
    REQUIRE(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE) == 0);
    Mat_VarFree(var);
  }
  Mat_Close(mat);
}

// The [[experiment]] of a minimal identify job whose lines are `lines`.
JobFile Experiment(const fs::path& dir, const std::string& lines) {
  return JobFile::Parse("name = \"spec\"\n[[experiment]]\nname = \"e\"\n" + lines, dir / "job.toml");
}

std::string ReadError(const JobFile& job) {
  try {
    ReadExperiments(job.root());
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("expected an InputError");
  return {};
}

TEST_CASE("A MAT experiment takes units = {...}: channels and index carry them, values in SI", "[identify][app][io]") {
  TempDir tmp;
  WriteMat(tmp.path() / "log.mat");
  // Without units the channels have none (what the outputs showed as "y []"), and the file is read.
  const JobFile bare = Experiment(tmp.path(), "file = \"log.mat\"\nindex_column = \"t\"\ninput = \"u\"\noutput = \"y\"\n");
  const std::vector<ExperimentSpec> plain = ReadExperiments(bare.root());
  REQUIRE(plain.size() == 1);
  CHECK(plain[0].data.Find("y").unit.empty());

  // With units: ms on the index (so 0.5 ms steps), V on u, mm/s on y (1 mm/s = 1e-3 m/s).
  const JobFile job = Experiment(tmp.path(),
                                 "file = \"log.mat\"\nindex_column = \"t\"\ninput = \"u\"\noutput = \"y\"\n"
                                 "units = { t = \"ms\", u = \"V\", y = \"mm/s\" }\n");
  const std::vector<ExperimentSpec> e = ReadExperiments(job.root());
  job.root().String("name");
  job.CheckAllKeysUsed();  // `units` is a key of a MAT experiment now
  const io::Dataset& d = e[0].data;
  CHECK(d.Find("u").unit == "V");
  CHECK(d.Find("y").unit == "m/s");
  CHECK(d.Find("y").source_unit == "mm/s");
  CHECK(d.Find("y").values[3] == Approx(6.0e-3).epsilon(1e-15));
  CHECK(d.index_unit == "s");
  CHECK(d.sample_time == Approx(0.5e-3).epsilon(1e-12));

  // A key the file does not have, and a spelling derrick does not know: named.
  CHECK_THAT(ReadError(Experiment(tmp.path(), "file = \"log.mat\"\ninput = \"u\"\noutput = \"y\"\nunits = { w = \"V\" }\n")),
             Contains("log.mat") && Contains("'w'") && Contains("not read"));
  const std::string bad_unit = ReadError(
      Experiment(tmp.path(), "file = \"log.mat\"\ninput = \"u\"\noutput = \"y\"\nunits = { u = \"volts\" }\n"));
  CHECK_THAT(bad_unit, Contains("job.toml:7:") && Contains("[experiment[0].units.u]") && Contains("'volts'"));
}

TEST_CASE("An experiment's columns in units derrick does not know: kept while unused, refused when used",
          "[identify][app][io]") {
  TempDir tmp;
  {
    std::ofstream csv(tmp.path() / "log.csv");
    csv << "time (s),u (V),y (m/s),gas (Euc)\n";
    for (int k = 0; k < 20; ++k) csv << 0.1 * k << "," << (k / 5 % 2) << "," << 0.3 * k << "," << 1 + k << "\n";
  }
  const std::string common = "file = \"log.csv\"\nindex_column = \"time\"\n";
  const std::vector<ExperimentSpec> e = ReadExperiments(Experiment(tmp.path(), common + "input = \"u\"\noutput = \"y\"\n").root());
  CHECK(e[0].data.Find("gas").unit_unknown());
  CHECK(e[0].data.Find("y").unit == "m/s");

  const std::string used = ReadError(Experiment(tmp.path(), common + "input = \"u\"\noutput = \"gas\"\n"));
  CHECK_THAT(used, Contains("job.toml:7:") && Contains("[experiment[0].output]") && Contains("log.csv") &&
                       Contains("'gas'") && Contains("'Euc'") && Contains("units = {"));
  // Given a unit in the job, it can be used.
  const std::vector<ExperimentSpec> given = ReadExperiments(
      Experiment(tmp.path(), common + "input = \"u\"\noutput = \"gas\"\nunits = { gas = \"1\" }\n").root());
  CHECK(given[0].data.Find("gas").unit == "1");
  // The index is not a signal an identification can take: said so, not "no channel".
  CHECK_THAT(ReadError(Experiment(tmp.path(), common + "input = \"time\"\noutput = \"y\"\n")),
             Contains("[experiment[0].input]") && Contains("'time' is the index"));
}

TEST_CASE("A log of one row is refused at `file`, saying that two are needed", "[identify][app][io]") {
  TempDir tmp;
  std::ofstream(tmp.path() / "one.csv") << "u (V),y (V)\n1,2\n";
  const std::string error = ReadError(
      Experiment(tmp.path(), "file = \"one.csv\"\nsample_time = 0.1\ninput = \"u\"\noutput = \"y\"\n"));
  CHECK_THAT(error, Contains("job.toml:4:") && Contains("[experiment[0].file]") && Contains("one.csv") &&
                        Contains("at least 2 rows"));
  CHECK_THAT(error, !Contains("uniform time step"));
}

TEST_CASE("The Volve GenTime WITSML log is read although three curves are in 'Euc'", "[identify][app][io][data]") {
  const fs::path path = fs::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" / "volve_witsml" /
                        "F-4_GenTime_time_log_1_6_1_00022.xml";
  if (!fs::exists(path)) {
    DERRICK_SKIP(path << " is missing (the shared data folder is not installed)");
  }
  TempDir tmp;
  const std::string common = "file = \"" + path.string() + "\"\nnulls = \"interpolate\"\nresample = 3.0\ninput = \"SURF_RPM\"\n";
  const std::vector<ExperimentSpec> e = ReadExperiments(Experiment(tmp.path(), common + "output = \"TORQUE_AVG\"\n").root());
  REQUIRE(e.size() == 1);
  CHECK(e[0].data.Find("TORQUE_AVG").unit == "N.m");
  const std::string used = ReadError(Experiment(tmp.path(), common + "output = \"TOTGAS\"\n"));
  CHECK_THAT(used, Contains("[experiment[0].output]") && Contains("F-4_GenTime_time_log_1_6_1_00022.xml") &&
                       Contains("'TOTGAS'") && Contains("'Euc'"));
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("An in-memory table stands in for its CSV file: the same dataset, the same messages", "[identify][app][io]") {
  TempDir tmp;
  std::string csv = "time [ms],u [V],y [mm/s]\n";  // 20 rows: an experiment needs 10 at least
  for (int k = 0; k < 20; ++k) csv += std::to_string(500 * k) + "," + std::to_string(k / 5 % 2) + "," + std::to_string(2 * k) + "\n";
  {
    std::ofstream f(tmp.path() / "log.csv");
    f << csv;
  }
  const std::string lines = "index_column = \"time\"\ninput = \"u\"\noutput = \"y\"\n";
  const std::vector<ExperimentSpec> from_file = ReadExperiments(Experiment(tmp.path(), "file = \"log.csv\"\n" + lines).root());
  // The same name, resolved against the job's folder, now held in memory: the file is not read.
  const std::map<fs::path, std::string> tables = {{(tmp.path() / "memory.csv").lexically_normal(), csv}};
  ScopedInMemoryTables scope(&tables);
  const std::vector<ExperimentSpec> from_memory = ReadExperiments(Experiment(tmp.path(), "file = \"memory.csv\"\n" + lines).root());
  REQUIRE(from_memory.size() == 1);
  CHECK(from_memory[0].data.index == from_file[0].data.index);  // ms → s
  CHECK(from_memory[0].data.Find("y").values == from_file[0].data.Find("y").values);  // mm/s → m/s
  CHECK(from_memory[0].data.Find("y").unit == "m/s");
  // Errors name the in-memory table by its path, as they would the file.
  CHECK_THAT(ReadError(Experiment(tmp.path(), "file = \"memory.csv\"\nindex_column = \"time\"\ninput = \"torque\"\noutput = \"y\"\n")),
             Contains("memory.csv") && Contains("torque"));
  // A name that is not in the table is a file as before: here a missing one.
  CHECK_THAT(ReadError(Experiment(tmp.path(), "file = \"elsewhere.csv\"\n" + lines)), Contains("elsewhere.csv"));
}

}  // namespace
}  // namespace derrick::app
