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

TEST_CASE("ProgressPrinter writes whole lines to a file, at most one per piped interval", "[app]") {
  File file(std::tmpfile(), &std::fclose);
  REQUIRE(file);
  {
    ProgressPrinter progress("tune", {.piped_interval_s = 60.0}, file.get());
    CHECK(progress.enabled());
    progress.Iteration(1, 0.5);   // the first: printed
    progress.Iteration(2, 0.25);  // within the interval: dropped
    progress.Finish("done");      // never throttled
  }
  const std::string text = Contents(file.get());
  CHECK(CountLines(text) == 2);
  CHECK(text.rfind("tune: iteration 1  cost 0.5 [", 0) == 0);
  CHECK(text.find("tune: done [") != std::string::npos);
  CHECK(text.find('\r') == std::string::npos);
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
  double now_s = 0.0;  // the printer's clock, stepped by hand
  ProgressPrinter progress("tune", {.force = true, .min_interval_s = 0.1, .clock_s = [&] { return now_s; }},
                           file.get());
  REQUIRE(progress.enabled());
  progress.Iteration(1, 0.5);  // First update: printed.
  for (int i = 2; i < 1000; ++i) {
    now_s = 0.0999 * i / 1000.0;
    progress.Iteration(i, 0.25);  // Within 0.1 s: all dropped.
  }
  const std::string after_burst = Contents(file.get());
  CHECK(CountLines(after_burst) == 1);
  CHECK(after_burst.rfind("tune: iteration 1  cost 0.5 [", 0) == 0);
  CHECK(after_burst.find('\r') == std::string::npos);  // A file gets whole lines, no redrawing.

  now_s = 0.15;
  progress.Update("iteration 1000");  // The interval has passed: printed.
  progress.Finish("converged");       // Never throttled.
  progress.Update("ignored after Finish");
  const std::string text = Contents(file.get());
  CHECK(CountLines(text) == 3);
  CHECK(text.find("tune: iteration 1000 [0.15 s]") != std::string::npos);  // the time is the clock's
  CHECK(text.find("tune: converged [") != std::string::npos);
  CHECK(text.find("ignored") == std::string::npos);
}

TEST_CASE("ProgressPrinter::Fraction gives the share done and, once an item is done, the time left", "[app]") {
  File file(std::tmpfile(), &std::fclose);
  REQUIRE(file);
  ProgressPrinter progress("simulate", {.force = true, .min_interval_s = 0.0}, file.get());
  progress.Fraction(0, 4, "case a");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  progress.Fraction(1, 4, "case b");
  const std::string text = Contents(file.get());
  CHECK(text.find("simulate: 0 %  case a [") != std::string::npos);
  CHECK(text.find("0 %  case a  ~") == std::string::npos);  // nothing done: no estimate
  CHECK(text.find("simulate: 25 %  case b  ~") != std::string::npos);
  CHECK(text.find(" s left [") != std::string::npos);
}

TEST_CASE("Stopwatch measures elapsed steady time", "[app]") {
  Stopwatch watch;
  // Long enough that the check after Reset() holds unless this thread is descheduled for 0.2 s.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const double first = watch.ElapsedSeconds();
  CHECK(first >= 0.200);  // sleep_for sleeps at least as long as asked.
  CHECK(watch.ElapsedSeconds() >= first);  // Monotonic.
  watch.Reset();
  CHECK(watch.ElapsedSeconds() < first);
}

}  // namespace
}  // namespace derrick::app
