#include "support/output_directory.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <memory>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "support/report.h"
#include "temp_dir.h"
#include "skip.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;
using testing::Entries;
using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;
using testing::ScopedPath;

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

TEST_CASE("OutputDirectory: the folders made for --out go again with a job that ends without Commit", "[app]") {
  TempDir tmp;
  SECTION("every created folder is removed, the existing one kept") {
    { OutputDirectory out(tmp.path() / "a" / "b" / "job"); }
    CHECK(Entries(tmp.path()).empty());
  }
  SECTION("a folder that holds somebody's file meanwhile is kept, with the folders above it") {
    {
      OutputDirectory out(tmp.path() / "a" / "b" / "job");
      WriteFile(tmp.path() / "a" / "notes.txt", "mine");
    }
    CHECK(Entries(tmp.path()) == std::vector<std::string>{"a"});
    CHECK(Entries(tmp.path() / "a") == std::vector<std::string>{"notes.txt"});
  }
  SECTION("a committed job keeps them") {
    {
      OutputDirectory out(tmp.path() / "a" / "job");
      out.Commit();
    }
    CHECK(Entries(tmp.path() / "a") == std::vector<std::string>{"job"});
  }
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

TEST_CASE("OutputDirectory: a rerun replaces only what derrick wrote and keeps the user's files", "[app]") {
  // Issue 13, item 2: notes.txt next to summary.json used to vanish with the rerun.
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  {
    OutputDirectory first(final_dir);
    WriteTextFileAtomically(first.PathFor("old.csv"), "old\n");
    WriteTextFileAtomically(first.PathFor("summary.json"), "1\n");
    first.Commit();
  }
  CHECK(ReadFile(final_dir / kMarker).find("\nold.csv\nsummary.json\n") != std::string::npos);
  WriteFile(final_dir / "notes.txt", "my notes\n");
  fs::create_directories(final_dir / "mine" / "deeper");
  WriteFile(final_dir / "mine" / "deeper" / "a.txt", "a\n");
  {
    OutputDirectory second(final_dir);
    WriteTextFileAtomically(second.PathFor("summary.json"), "2\n");
    second.Commit();
  }
  // derrick's old.csv is gone (this run did not write it); the user's entries are all there.
  CHECK(Entries(final_dir) == std::vector<std::string>{kMarker, "mine", "notes.txt", "summary.json"});
  CHECK(ReadFile(final_dir / "summary.json") == "2\n");
  CHECK(ReadFile(final_dir / "notes.txt") == "my notes\n");
  CHECK(ReadFile(final_dir / "mine" / "deeper" / "a.txt") == "a\n");
  // The manifest lists only derrick's files, so a third run keeps the user's files again.
  const std::string manifest = ReadFile(final_dir / kMarker);
  CHECK(manifest.find("\nsummary.json\n") != std::string::npos);
  CHECK(manifest.find("notes.txt") == std::string::npos);
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"job"});
}

TEST_CASE("OutputDirectory: a user's file that the new run would overwrite is refused, nothing changes", "[app]") {
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  const bool legacy = GENERATE(false, true);
  INFO((legacy ? "a marker of an older derrick (no list)" : "a manifest that does not list the file"));
  {
    OutputDirectory first(final_dir);
    WriteTextFileAtomically(first.PathFor("summary.json"), "1\n");
    first.Commit();
  }
  WriteFile(final_dir / "report.md", "the user's own report\n");
  if (legacy) WriteFile(final_dir / kMarker, "Written by derrick. A later run may replace this directory.\n");
  OutputDirectory second(final_dir);
  WriteTextFileAtomically(second.PathFor("report.md"), "derrick's report\n");
  WriteTextFileAtomically(second.PathFor("summary.json"), "2\n");
  try {
    second.Commit();
    FAIL("Commit replaced a file derrick did not write");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("'report.md', which derrick did not write"));
  }
  CHECK(ReadFile(final_dir / "report.md") == "the user's own report\n");
  CHECK(ReadFile(final_dir / "summary.json") == "1\n");
}

TEST_CASE("OutputDirectory: staging folders of dead processes are removed, a live one's and strangers' kept", "[app]") {
  // Issue 13, item 3: a process killed with SIGKILL leaves <out>.partial-<pid>-<n>.
  TempDir tmp;
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);  // `child` is now a pid of no process
  const fs::path parent = tmp.path();
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  for (const std::string& name : {"job.partial-" + dead + "-0", "job.old-" + dead + "-3", "job.partial-" + live + "-0"}) {
    fs::create_directories(parent / name);
    WriteFile(parent / name / kMarker, "Written by derrick.\n");
    WriteFile(parent / name / "summary.json", "{}\n");
  }
  fs::create_directories(parent / ("job.partial-" + dead + "-1"));  // empty: died before its marker
  fs::create_directories(parent / ("job.partial-" + dead + "-2"));  // not derrick's: no marker, not empty
  WriteFile(parent / ("job.partial-" + dead + "-2") / "data.csv", "1\n");
  fs::create_directories(parent / ("other.partial-" + dead + "-0"));  // another output's leftovers
  WriteFile(parent / ("other.partial-" + dead + "-0") / kMarker, "Written by derrick.\n");
  {
    OutputDirectory out(parent / "job");
    WriteTextFileAtomically(out.PathFor("summary.json"), "{}\n");
    out.Commit();
  }
  std::vector<std::string> kept = {"job", "job.partial-" + dead + "-2", "job.partial-" + live + "-0",
                                   "other.partial-" + dead + "-0"};
  std::sort(kept.begin(), kept.end());
  CHECK(Entries(parent) == kept);
}

TEST_CASE("OutputDirectory: an --out that cannot be created is bad input naming the user's path", "[app]") {
  // Issue 13, item 8 (a file where a folder must be: fails for root too, unlike permissions).
  TempDir tmp;
  WriteFile(tmp.path() / "a_file", "x\n");
  const fs::path given = tmp.path() / "a_file" / "job";
  try {
    OutputDirectory out(given);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("output directory '" + given.string() + "' cannot be written"));
    CHECK_THAT(e.what(), !Catch::Contains("partial"));
  }
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"a_file"});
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

TEST_CASE("OutputDirectory: an --out that is a symbolic link writes into its folder, one to nothing is refused", "[app]") {
  TempDir tmp;
  fs::create_directory(tmp.path() / "target");
  fs::create_directory_symlink(tmp.path() / "target", tmp.path() / "link");
  {
    OutputDirectory out(tmp.path() / "link");
    WriteFile(out.PathFor("a.txt"), "A");
    out.Commit();
  }
  CHECK(fs::is_symlink(tmp.path() / "link"));  // replaced by a folder before, the target left empty
  CHECK(ReadFile(tmp.path() / "target" / "a.txt") == "A");
  fs::create_directory_symlink(tmp.path() / "nowhere", tmp.path() / "dangling");
  CHECK_THROWS_WITH(OutputDirectory::Check(tmp.path() / "dangling", {}),
                    Catch::Contains("is a symbolic link to '" + (tmp.path() / "nowhere").string() + "', which does not exist"));
  CHECK_THROWS_AS(OutputDirectory(tmp.path() / "dangling"), InputError);
  CHECK(Entries(tmp.path()) == std::vector<std::string>{"dangling", "link", "target"});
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

// ---------------------------------------------------------------------------------------------
// Figures: OutputDirectory::Plot under --plots, overlapped rendering, failure, abandonment.

PlotSpec SmallSpec() {
  PlotSpec spec;
  spec.title = "bit speed";
  spec.x_label = "time [s]";
  spec.y_label = "bit speed [rad/s]";
  PlotSeries s{"bit_speed", {}, {}};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(0.01 * i);
    s.y.push_back(std::sin(0.1 * i));
  }
  spec.series = {s};
  return spec;
}

// A stand-in "gnuplot" in `dir`, first on PATH while the returned object lives: it reads the
// script, runs `before_writing` (shell), then writes a few bytes to every "set output" file,
// then runs `after_writing`. Deterministic control over when and how a render ends.
std::unique_ptr<ScopedPath> FakeGnuplot(const fs::path& dir, const std::string& before_writing,
                                        const std::string& after_writing = "exit 0") {
  fs::create_directories(dir);
  const fs::path exe = dir / "gnuplot";
  // Called as `gnuplot -d -c /dev/stdin <png> <svg>` (either may be empty): it writes both.
  WriteFile(exe, "#!/bin/sh\nscript=$(cat)\n" + before_writing + "\n" +
                     "for f in \"$4\" \"$5\"; do [ -n \"$f\" ] && printf 'fake image\\n' > \"$f\"; done\n" +
                     after_writing + "\n");
  fs::permissions(exe, fs::perms::owner_all);
  return std::make_unique<ScopedPath>(dir.string() + ":/usr/bin:/bin");
}

TEST_CASE("OutputDirectory::Plot writes exactly the formats of --plots and names them", "[app]") {
  const PlotFormats formats = GENERATE(PlotFormats::kPng, PlotFormats::kSvg, PlotFormats::kAll, PlotFormats::kNone);
  INFO("--plots " << ToString(formats));
  if (formats != PlotFormats::kNone && !IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  TempDir tmp;
  const fs::path final_dir = tmp.path() / "job";
  OutputDirectory out(final_dir, {}, formats);
  CHECK(out.plot_formats() == formats);
  const PlotFiles files = out.Plot(SmallSpec(), "bit_speed");
  ReportBuilder report;
  report.Image("bit speed", files);
  out.Commit();

  std::vector<std::string> expected;
  if (formats == PlotFormats::kPng || formats == PlotFormats::kAll) expected.push_back("bit_speed.png");
  if (formats == PlotFormats::kSvg || formats == PlotFormats::kAll) expected.push_back("bit_speed.svg");
  CHECK(files.files == expected);
  CHECK(out.plot_files() == expected);
  std::vector<std::string> entries = expected;
  entries.insert(entries.begin(), kMarker);
  CHECK(Entries(final_dir) == entries);  // No other image, no temporary file.
  if (formats == PlotFormats::kNone) {
    CHECK(files.image().empty());
    CHECK(report.str().empty());  // No link to a file that does not exist.
  } else {
    CHECK(files.image() == expected.front());  // The PNG if there is one, else the SVG.
    CHECK(report.str() == "![bit speed](" + expected.front() + ")\n");
  }
  if (formats == PlotFormats::kPng || formats == PlotFormats::kAll) {
    CHECK(ReadFile(final_dir / "bit_speed.png").substr(1, 3) == "PNG");
  }
  if (formats == PlotFormats::kSvg || formats == PlotFormats::kAll) {
    CHECK(ReadFile(final_dir / "bit_speed.svg").find("<svg") != std::string::npos);
  }
}

TEST_CASE("OutputDirectory::Plot checks the name and the figure under every format", "[app]") {
  TempDir tmp;
  const ScopedPath no_gnuplot(tmp.path().string());  // --plots none needs no gnuplot.
  OutputDirectory out(tmp.path() / "job", {}, PlotFormats::kNone);
  CHECK(out.Plot(SmallSpec(), "fine").files.empty());
  CHECK_THROWS_AS(out.Plot(SmallSpec(), "../escape"), InputError);
  PlotSpec bad = SmallSpec();
  bad.series[0].y.pop_back();
  CHECK_THROWS_AS(out.Plot(bad, "bad"), std::invalid_argument);
  CHECK(out.plot_files().empty());
  out.Commit();
  CHECK(Entries(tmp.path() / "job") == std::vector<std::string>{kMarker});
}

TEST_CASE("OutputDirectory::Plot returns while gnuplot renders, Commit waits for it", "[app]") {
  TempDir tmp;
  const fs::path gate = tmp.path() / "gate";
  // The stand-in writes nothing until the test creates the gate file (at most 20 s, then it fails).
  const auto path = FakeGnuplot(tmp.path() / "bin", "n=0; while [ ! -e '" + gate.string() +
                                                        "' ]; do n=$((n+1)); [ $n -gt 2000 ] && exit 9; sleep 0.01; done");
  const fs::path final_dir = tmp.path() / "out" / "job";
  OutputDirectory out(final_dir, {}, PlotFormats::kAll);
  const PlotFiles a = out.Plot(SmallSpec(), "a");
  const PlotFiles b = out.Plot(SmallSpec(), "b");
  WriteTextFileAtomically(out.PathFor("summary.json"), "{}\n");  // Other work while both render.
  // Plot() has returned, and the renders are still held at the gate: no image yet.
  CHECK(Entries(out.staging_dir()) == std::vector<std::string>{kMarker, "summary.json"});
  CHECK(out.plot_files() == std::vector<std::string>{"a.png", "a.svg", "b.png", "b.svg"});
  WriteFile(gate, "go");
  out.Commit();
  CHECK(Entries(final_dir) == std::vector<std::string>{kMarker, "a.png", "a.svg", "b.png", "b.svg", "summary.json"});
  CHECK(ReadFile(final_dir / "a.png") == "fake image\n");
}

TEST_CASE("OutputDirectory: a failed render makes Commit throw and the job leave nothing", "[app]") {
  TempDir tmp;
  const auto path = FakeGnuplot(tmp.path() / "bin", "", "echo 'fake gnuplot: no font' >&2; exit 3");
  const fs::path final_dir = tmp.path() / "out" / "job";
  try {
    OutputDirectory out(final_dir, {}, PlotFormats::kPng);
    WriteTextFileAtomically(out.PathFor("summary.json"), "{}\n");
    out.Plot(SmallSpec(), "a");
    out.Commit();
    FAIL("Commit did not throw");
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("'bit speed'") && Catch::Contains("exit status 3") &&
                            Catch::Contains("fake gnuplot: no font"));
  }
  CHECK_FALSE(fs::exists(tmp.path() / "out"));  // No final or staging directory, not even their parent.
  CHECK(::waitpid(-1, nullptr, WNOHANG) == -1);
  CHECK(errno == ECHILD);
}

TEST_CASE("OutputDirectory: a job that fails while figures render kills them and leaves nothing", "[app]") {
  TempDir tmp;
  // A render that would take a minute; `exec` so that the killed process is the sleeping one.
  const auto path = FakeGnuplot(tmp.path() / "bin", "exec sleep 60");
  const fs::path final_dir = tmp.path() / "out" / "job";
  const auto start = std::chrono::steady_clock::now();
  try {
    OutputDirectory out(final_dir, {}, PlotFormats::kAll);
    out.Plot(SmallSpec(), "a");
    out.Plot(SmallSpec(), "b");
    throw std::runtime_error("the solver failed");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "the solver failed");
  }
  // Not a timing test: a minute would mean the children were waited for instead of killed.
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(30));
  CHECK_FALSE(fs::exists(tmp.path() / "out"));
  CHECK(::waitpid(-1, nullptr, WNOHANG) == -1);
  CHECK(errno == ECHILD);
}

}  // namespace
}  // namespace derrick::app
