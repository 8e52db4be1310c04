#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "derrick/input_error.h"
#include "derrick/number_format.h"

namespace derrick::sim {

/// Fixed-step timing of one simulation (DESIGN.md §4): the plant step dt, the controller sample
/// time (an integer multiple of dt, held by a zero-order hold) and the logging interval (also a
/// multiple of dt). Time is k·dt, never a running sum, so long runs do not drift.
struct SimulationClock {
  double dt = 1e-5;
  double duration = 1.0;
  int64_t steps = 0;          ///< number of plant steps
  int64_t control_every = 1;  ///< plant steps per controller sample
  int64_t log_every = 1;      ///< plant steps per logged row

  double TimeAt(int64_t k) const { return static_cast<double>(k) * dt; }
  int64_t LoggedRows() const { return steps / log_every + 1; }
};

/// Builds a clock and checks it. `where` names the job section in the error messages.
/// Throws InputError for dt ≤ 0, duration ≤ 0, or a sample / log time that is not a positive
/// integer multiple of dt (within 1e-9 relative).
inline int64_t MultipleOfDt(double value, double dt, const char* key, const std::string& where) {
  // Six significant digits say which value is meant; std::to_string's fixed notation would
  // write 1e300 with 300 digits and 1e-7 as 0.000000.
  const auto seconds = [](double x) { return FormatNumber(x, 6) + " s"; };
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(where + ": " + key + " must be > 0, got " + FormatNumber(value, 6));
  }
  const double ratio = value / dt;
  const double rounded = std::round(ratio);
  if (rounded < 1.0) {
    throw InputError(where + ": " + key + " = " + seconds(value) + " is shorter than the step dt = " + seconds(dt) +
                     " (it must be an integer multiple of dt)");
  }
  if (std::abs(ratio - rounded) > 1e-9 * std::max(1.0, ratio)) {
    throw InputError(where + ": " + key + " = " + seconds(value) + " is not an integer multiple of dt = " + seconds(dt));
  }
  return static_cast<int64_t>(rounded);
}

inline SimulationClock MakeClock(double dt, double duration, double sample_time, double log_interval,
                                 const std::string& where) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError(where + ": dt must be > 0, got " + FormatNumber(dt, 6));
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    throw InputError(where + ": duration must be > 0, got " + FormatNumber(duration, 6));
  }
  SimulationClock c;
  c.dt = dt;
  c.duration = duration;
  c.steps = static_cast<int64_t>(std::llround(duration / dt));
  if (c.steps < 1) {
    throw InputError(where + ": duration = " + FormatNumber(duration, 6) + " s is shorter than one step dt = " +
                     FormatNumber(dt, 6) + " s");
  }
  if (c.steps > int64_t{20'000'000'000}) throw InputError(where + ": duration/dt exceeds 2e10 steps");
  c.control_every = MultipleOfDt(sample_time, dt, "sample_time", where);
  c.log_every = MultipleOfDt(log_interval, dt, "log_interval", where);
  return c;
}

}  // namespace derrick::sim
