#pragma once

#include <chrono>

namespace derrick::app {

/// A stopwatch on the monotonic clock, for the timings in summary.json and the progress line.
/// steady_clock, not system_clock: wall-clock adjustments (NTP, DST) must not produce negative or
/// inflated durations.
///
///   Stopwatch watch;
///   RunJob();
///   summary["timings"]["total_s"] = watch.ElapsedSeconds();
class Stopwatch final {
 public:
  using Clock = std::chrono::steady_clock;

  Stopwatch() : start_(Clock::now()) {}

  /// Restarts from zero.
  void Reset() { start_ = Clock::now(); }

  /// Seconds since construction or the last Reset().
  double ElapsedSeconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  Clock::time_point start_;
};

}  // namespace derrick::app
