#include "support/output_directory.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "temp_dir.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::Entries;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

const std::string kMarker(OutputDirectory::kMarkerFileName);

TEST_CASE("OutputDirectory: files are staged next to the final directory and appear on Commit", "[app]") {
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "out" / "job";
  OutputDirectory out(final_dir);

  CHECK(out.final_dir() == final_dir);
  CHECK(out.staging_dir().parent_path() == final_dir.parent_path());
  CHECK(out.staging_dir().filename().string().find("job.partial-") == 0);
  CHECK(fs::is_directory(out.staging_dir()));
  CHECK_FALSE(fs::exists(final_dir));  // Nothing visible until Commit.

  WriteTextFileAtomically(out.PathFor("summary.json"), "{}\n");
  WriteTextFileAtomically(out.PathFor("response.csv"), "time [s]\n0\n");
  CHECK(out.PathFor("summary.json").parent_path() == out.staging_dir());
  out.Commit();

  CHECK(out.committed());
  CHECK(Entries(tmp.path() / "out") == std::vector<std::string>{"job"});  // Staging dir gone.
  CHECK(Entries(final_dir) == std::vector<std::string>{kMarker, "response.csv", "summary.json"});
  CHECK(ReadFile(final_dir / "summary.json") == "{}\n");
}

TEST_CASE("OutputDirectory: destruction without Commit leaves nothing", "[app]") {
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  SECTION("scope ends") {
    OutputDirectory out(final_dir);
    WriteTextFileAtomically(out.PathFor("partial.csv"), "1\n");
  }
  SECTION("an exception unwinds the job") {
    try {
      OutputDirectory out(final_dir);
      WriteTextFileAtomically(out.PathFor("partial.csv"), "1\n");
      throw std::runtime_error("solver failed");
    } catch (const std::runtime_error&) {
    }
  }
  CHECK(Entries(tmp.path()).empty());
}

TEST_CASE("OutputDirectory: Commit replaces a previous output completely", "[app]") {
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  {
    OutputDirectory first(final_dir);
    WriteTextFileAtomically(first.PathFor("old.csv"), "old\n");
    WriteTextFileAtomically(first.PathFor("summary.json"), "1\n");
    first.Commit();
  }
  {
    OutputDirectory second(final_dir);
    WriteTextFileAtomically(second.PathFor("summary.json"), "2\n");
    // Until Commit, readers still see the first output.
    CHECK(ReadFile(final_dir / "summary.json") == "1\n");
    second.Commit();
  }
  CHECK(Entries(final_dir) == std::vector<std::string>{kMarker, "summary.json"});  // old.csv is gone.
  CHECK(ReadFile(final_dir / "summary.json") == "2\n");
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"job"});  // No ".old" or ".partial" left.
}

TEST_CASE("OutputDirectory: an empty existing directory is replaced", "[app]") {
  TempDir tmp;
  fs::create_directories(tmp.path() / "job");
  OutputDirectory out(tmp.path() / "job");
  WriteTextFileAtomically(out.PathFor("a.txt"), "a");
  out.Commit();
  CHECK(Entries(tmp.path() / "job") == std::vector<std::string>{kMarker, "a.txt"});
}

TEST_CASE("OutputDirectory: refuses to replace a non-empty directory that derrick did not write", "[app]") {
  TempDir tmp;
  const fs::path home_like = tmp.path() / "documents";
  fs::create_directories(home_like);
  WriteFile(home_like / "thesis.tex", "precious");

  CHECK_THROWS_AS(OutputDirectory(home_like), InputError);
  CHECK(ReadFile(home_like / "thesis.tex") == "precious");
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"documents"});  // No staging dir created.

  SECTION("also when such a directory appears while the job runs") {
    const fs::path final_dir = tmp.path() / "job";
    OutputDirectory out(final_dir);
    WriteTextFileAtomically(out.PathFor("a.txt"), "a");
    fs::create_directories(final_dir);
    WriteFile(final_dir / "mine.txt", "mine");
    CHECK_THROWS_AS(out.Commit(), InputError);
    CHECK_FALSE(out.committed());
    CHECK(Entries(final_dir) == std::vector<std::string>{"mine.txt"});
  }
}

TEST_CASE("OutputDirectory: refuses an output directory that is or contains an input", "[app]") {
  TempDir tmp;
  const fs::path examples = tmp.path() / "examples";
  fs::create_directories(examples);
  const fs::path job = examples / "job.toml";
  WriteFile(job, "name = 'x'\n");

  CHECK_THROWS_AS(OutputDirectory(examples, {job}), InputError);
  CHECK_THROWS_AS(OutputDirectory(tmp.path() / "other" / ".." / "examples", {job}), InputError);
  CHECK_THROWS_AS(OutputDirectory(tmp.path(), {job}), InputError);  // An ancestor of the input.
  CHECK_THROWS_AS(OutputDirectory(job, {job}), InputError);          // The input itself.
  CHECK_THROWS_WITH(OutputDirectory(examples, {job}), Catch::Contains("job.toml"));
  CHECK(ReadFile(job) == "name = 'x'\n");

  // "examples/job" is a sibling-by-prefix of "examples/job.toml", not a parent of it.
  OutputDirectory beside(examples / "job", {job});
  beside.Commit();
  CHECK(fs::is_directory(examples / "job"));
  CHECK(ReadFile(job) == "name = 'x'\n");
}

TEST_CASE("OutputDirectory: refuses a final path that is a file", "[app]") {
  TempDir tmp;
  WriteFile(tmp.path() / "job", "a file");
  CHECK_THROWS_AS(OutputDirectory(tmp.path() / "job"), InputError);
  CHECK_THROWS_AS(OutputDirectory(""), InputError);
}

TEST_CASE("OutputDirectory: PathFor accepts only plain file names", "[app]") {
  TempDir tmp;
  OutputDirectory out(tmp.path() / "job");
  CHECK(out.PathFor("bit_speed.svg") == out.staging_dir() / "bit_speed.svg");
  for (const char* bad : {"", ".", "..", "../escape.csv", "a/b.csv", "/etc/passwd", "a\\b", "x..y",
                          ".derrick-output"}) {
    INFO(bad);
    CHECK_THROWS_AS(out.PathFor(bad), InputError);
  }
  out.Commit();
  CHECK_THROWS_AS(out.PathFor("late.csv"), std::logic_error);
  CHECK_THROWS_AS(out.Commit(), std::logic_error);
}

TEST_CASE("OutputDirectory: a moved-to object owns the staging directory", "[app]") {
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  OutputDirectory outer(tmp.path() / "unused");
  {
    OutputDirectory inner(final_dir);
    WriteTextFileAtomically(inner.PathFor("a.txt"), "a");
    outer = std::move(inner);  // Drops outer's own staging dir; inner's destructor must not remove it.
  }
  CHECK(fs::exists(outer.PathFor("a.txt")));
  outer.Commit();
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"job"});
}

TEST_CASE("WriteTextFileAtomically replaces a file and leaves no temporary", "[app]") {
  TempDir tmp;
  const fs::path file = tmp.path() / "report.md";
  WriteTextFileAtomically(file, "one");
  WriteTextFileAtomically(file, "two");
  CHECK(ReadFile(file) == "two");

  // A writer that fails half-way leaves the previous file intact and no temporary behind.
  CHECK_THROWS_AS(WriteFileAtomically(file,
                                      [](std::ostream& out) {
                                        out << "half";
                                        throw std::runtime_error("disk full");
                                      }),
                  std::runtime_error);
  CHECK(ReadFile(file) == "two");
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"report.md"});

  CHECK_THROWS(WriteTextFileAtomically(tmp.path() / "missing_dir" / "x.txt", "x"));
}

}  // namespace
}  // namespace derrick::app
