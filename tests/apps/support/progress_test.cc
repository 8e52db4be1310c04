#include "support/progress.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "support/timer.h"

namespace derrick::app {
namespace {

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

std::string Contents(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  char buffer[1024];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) text.append(buffer, n);
  return text;
}

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n';
  return lines;
}

TEST_CASE("ProgressPrinter is silent when the stream is not a terminal, unless forced", "[app]") {
  File file(std::tmpfile(), &std::fclose);
  REQUIRE(file);
  {
    ProgressPrinter progress("tune", {}, file.get());
    CHECK_FALSE(progress.enabled());
    progress.Iteration(1, 0.5);
    progress.Finish("done");
  }
  CHECK(Contents(file.get()).empty());
}

TEST_CASE("ProgressPrinter: quiet wins over force", "[app]") {
  File file(std::tmpfile(), &std::fclose);
  REQUIRE(file);
  {
    ProgressPrinter progress("tune", {.quiet = true, .force = true}, file.get());
    CHECK_FALSE(progress.enabled());
    progress.Update("x");
  }
  CHECK(Contents(file.get()).empty());
}

TEST_CASE("ProgressPrinter throttles updates to the minimum interval", "[app]") {
  File file(std::tmpfile(), &std::fclose);
  REQUIRE(file);
  ProgressPrinter progress("tune", {.force = true, .min_interval_s = 0.1}, file.get());
  REQUIRE(progress.enabled());
  progress.Iteration(1, 0.5);                      // First update: printed.
  for (int i = 2; i < 1000; ++i) progress.Iteration(i, 0.25);  // Within 0.1 s: all dropped.
  const std::string after_burst = Contents(file.get());
  CHECK(CountLines(after_burst) == 1);
  CHECK(after_burst.rfind("tune: iteration 1  cost 0.5 [", 0) == 0);
  CHECK(after_burst.find('\r') == std::string::npos);  // A file gets whole lines, no redrawing.

  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  progress.Update("iteration 1000");  // The interval has passed: printed.
  progress.Finish("converged");       // Never throttled.
  progress.Update("ignored after Finish");
  const std::string text = Contents(file.get());
  CHECK(CountLines(text) == 3);
  CHECK(text.find("tune: iteration 1000 [") != std::string::npos);
  CHECK(text.find("tune: converged [") != std::string::npos);
  CHECK(text.find("ignored") == std::string::npos);
}

TEST_CASE("Stopwatch measures elapsed steady time", "[app]") {
  Stopwatch watch;
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const double first = watch.ElapsedSeconds();
  CHECK(first >= 0.030);  // sleep_for sleeps at least as long as asked.
  CHECK(watch.ElapsedSeconds() >= first);  // Monotonic.
  watch.Reset();
  CHECK(watch.ElapsedSeconds() < first);
}

}  // namespace
}  // namespace derrick::app
