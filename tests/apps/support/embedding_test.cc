// The hooks an embedder (the Python module) installs on the thread that runs a job
// (support/embedding.h): progress lines to a callback, and a stop request that ends the job at its
// next progress point or before it commits, leaving nothing.

#include "support/embedding.h"

#include <atomic>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "support/output_directory.h"
#include "support/progress.h"
#include "temp_dir.h"

namespace derrick::app {
namespace {

struct Lines {
  std::mutex mutex;
  std::vector<std::string> lines;
  EmbeddingHooks Hooks(const std::atomic<bool>* stop = nullptr) {
    EmbeddingHooks h;
    h.progress = [this](const std::string& line) {
      std::lock_guard lock(mutex);
      lines.push_back(line);
    };
    h.progress_interval_s = 3600.0;  // only the never-throttled first and last lines
    h.stop = stop;
    return h;
  }
};

TEST_CASE("Embedding hooks: progress goes to the callback, quiet or not, and nothing to the stream", "[app]") {
  Lines lines;
  const EmbeddingHooks hooks = lines.Hooks();
  std::FILE* file = std::tmpfile();
  REQUIRE(file);
  {
    ScopedEmbeddingHooks scope(&hooks);
    ProgressPrinter progress("simulate job", {.quiet = true}, file);
    CHECK(progress.enabled());
    progress.Fraction(0, 2, "case a");
    progress.Fraction(1, 2, "case b");  // within the interval: dropped
    progress.Finish("2 cases");
  }
  CHECK(std::ftell(file) == 0);
  std::fclose(file);
  REQUIRE(lines.lines.size() == 2);
  CHECK(lines.lines[0].rfind("simulate job: 0 %  case a [", 0) == 0);
  CHECK(lines.lines[1].rfind("simulate job: 2 cases [", 0) == 0);
  CHECK(lines.lines[0].find_first_of("\r\033\n") == std::string::npos);
}

TEST_CASE("Embedding hooks are per thread and restored by the scope", "[app]") {
  CHECK(CurrentEmbeddingHooks() == nullptr);
  Lines lines;
  const EmbeddingHooks hooks = lines.Hooks();
  {
    ScopedEmbeddingHooks scope(&hooks);
    CHECK(CurrentEmbeddingHooks() == &hooks);
    const EmbeddingHooks* seen_by_worker = &hooks;
    std::thread([&] { seen_by_worker = CurrentEmbeddingHooks(); }).join();
    CHECK(seen_by_worker == nullptr);
  }
  CHECK(CurrentEmbeddingHooks() == nullptr);
}

TEST_CASE("A stop request throws at the next progress point, on the hooked thread only", "[app]") {
  std::atomic<bool> stop{false};
  Lines lines;
  const EmbeddingHooks hooks = lines.Hooks(&stop);
  ScopedEmbeddingHooks scope(&hooks);
  ProgressPrinter progress("tune job", {.quiet = true});
  progress.Iteration(1, 0.5);  // not asked yet
  stop = true;
  CHECK_THROWS_AS(progress.Iteration(2, 0.25), StopRequested);
  CHECK_THROWS_AS(progress.Update("x"), StopRequested);
  CHECK_THROWS_AS(progress.Fraction(1, 2, "y"), StopRequested);
  // A solver's worker thread reporting through the same printer has no hooks: it never throws.
  bool threw = false;
  std::thread([&] {
    try {
      progress.Update("from a worker");
    } catch (const StopRequested&) {
      threw = true;
    }
  }).join();
  CHECK_FALSE(threw);
  CHECK_NOTHROW(progress.Finish("stopped"));
}

TEST_CASE("A stop request before the commit leaves no output folder", "[app]") {
  testing::TempDir tmp;
  const std::filesystem::path out = tmp.path() / "out";
  std::atomic<bool> stop{false};
  const EmbeddingHooks hooks{{}, 1.0, &stop};
  ScopedEmbeddingHooks scope(&hooks);
  {
    OutputDirectory dir(out, {}, PlotFormats::kNone);
    std::FILE* f = std::fopen(dir.PathFor("summary.json").c_str(), "w");
    REQUIRE(f);
    std::fclose(f);
    stop = true;
    CHECK_THROWS_AS(dir.Commit(), StopRequested);
  }
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK(std::filesystem::is_empty(tmp.path()));  // no out.partial-* either
}

}  // namespace
}  // namespace derrick::app
