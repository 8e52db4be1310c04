#pragma once

#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

#include "support/embedding.h"
#include "support/timer.h"

namespace derrick::app {

/// Options of ProgressPrinter. (At namespace scope rather than nested: a nested struct with default
/// member initialisers cannot be a defaulted constructor argument of its enclosing class.)
struct ProgressOptions {
  bool quiet = false;           ///< --quiet: print nothing.
  bool force = false;           ///< Print even when the stream is not a terminal.
  double min_interval_s = 0.1;  ///< Throttle on a terminal: at most one redraw per this many seconds.
  double piped_interval_s = 5.0;  ///< Throttle elsewhere (a pipe, a log file): one line per this many seconds.
  /// Seconds since the start, for the throttle and the times printed; empty: the steady clock. Tests
  /// step a clock of their own, so that the throttle does not depend on how fast the machine is.
  std::function<double()> clock_s;
};

/// The progress line of a long job on stderr (DESIGN.md §6): "tune: iteration 12  cost 3.2e-04
/// [14.2 s]", redrawn in place.
///
/// On a terminal the line is redrawn in place, at most every `min_interval_s` (0.1 s, ≤ 10 Hz: a
/// solver callback may call Update() thousands of times a second). Anywhere else (a pipe, a log
/// file, CI) whole lines are written, at most one per `piped_interval_s` (5 s), so that a long run
/// shows it lives without flooding the log; `force` uses the terminal's interval there too (tests).
/// `quiet` (--quiet) silences it. The first update and Finish() are never throttled.
///
///   ProgressPrinter progress("tune", {.quiet = options.quiet});
///   ... in the iteration callback:  progress.Iteration(summary.iteration, summary.cost);
///   progress.Finish("converged");
///
/// Update() is thread-safe (solvers may report from worker threads). Nothing goes to stdout.
///
/// Embedded (support/embedding.h): when the constructing thread has EmbeddingHooks with a progress
/// callback, every line goes to it instead of the stream, throttled to its interval, whether quiet
/// or not (quiet is about the terminal). Update(), Iteration() and Fraction() are the job's stop
/// points: they throw StopRequested on the thread whose hooks ask to stop (Finish() never throws).
class ProgressPrinter final {
 public:
  /// `stream` defaults to stderr; tests pass a temporary file together with `force`.
  explicit ProgressPrinter(std::string label, ProgressOptions options = {}, std::FILE* stream = stderr);
  /// Ends the progress line with a newline if anything was printed (Finish() without a message).
  ~ProgressPrinter();

  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  /// Shows "label: message [elapsed s]" unless throttled or disabled.
  void Update(std::string_view message);
  /// Update("iteration N  cost C").
  void Iteration(long iteration, double cost);
  /// Work of a known size: `done` of `total` items finished, then the message. On a terminal a bar
  /// "[######----] 60 %", everywhere the estimate of the time left from the rate so far
  /// ("~4.2 s left", once an item is done).
  void Fraction(long done, long total, std::string_view message);
  /// Shows the final message (never throttled) and ends the line. Later updates are ignored.
  void Finish(std::string_view message = {});

  /// False when quiet (or without a stream).
  bool enabled() const { return enabled_; }
  const Stopwatch& stopwatch() const { return stopwatch_; }

 private:
  void Print(std::string_view message, bool final_line);
  double Now() const { return options_.clock_s ? options_.clock_s() : stopwatch_.ElapsedSeconds(); }

  std::string label_;
  ProgressOptions options_;
  const EmbeddingHooks* hooks_;  // the constructing thread's, or null; set: lines go to hooks_->progress
  std::FILE* stream_;
  bool enabled_;
  bool redraw_;  // Terminal: redraw one line with '\r'. Otherwise one line per update.
  double interval_s_;  // the throttle in force
  bool printed_ = false;
  bool finished_ = false;
  double last_print_s_ = 0.0;
  Stopwatch stopwatch_;
  std::mutex mutex_;
};

}  // namespace derrick::app
