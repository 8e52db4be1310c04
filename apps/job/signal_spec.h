#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

#include "derrick/sim/signal.h"
#include "job/job_table.h"

namespace derrick::app {

/// Reads a scenario signal (DESIGN.md §4) from a job-file value, in SI.
///
/// The value is either a quantity (a number in SI, "6 rpm", or {value = 6, unit = "rpm"}) for a
/// constant, or a table with `type` and the parameters of that type. Values are in `unit`
/// (default: `si_unit`), converted to SI here; times, periods and frequencies are in s and Hz.
///   { type = "constant", value }
///   { type = "step", time, before = 0, after }
///   { type = "ramp", start = 0, slope, initial = 0, end = +inf }          slope in unit/s
///   { type = "table", time = [...], value = [...] }                       piecewise linear, held at the ends
///   { type = "sine", amplitude, frequency, phase = 0, offset = 0 }
///   { type = "chirp", amplitude, f0, f1, start, end, offset = 0 }
///   { type = "prbs", amplitude, offset = 0, bit_period, bits = 10, seed = 1 }
///   { type = "csv", file, time_column, value_column }                      file relative to the job file
/// `si_unit` is the dimension the consumer expects; a unit of another dimension is an error.
sim::Signal ReadSignal(const JobTable& parent, std::string_view key, std::string_view si_unit);

/// The first sample t = k·sample_time with t < end at which `signal(t)` breaks `holds`, or nullopt:
/// a job's check that a signal stays in its range (a rock stiffness >= 0) or does not move early (a
/// requirement's reference before its step_time). Over a million samples, a million are looked at,
/// evenly spread.
template <class Holds>
std::optional<double> FirstSampleBreaking(const sim::Signal& signal, double sample_time, double end, Holds holds) {
  const auto samples = static_cast<int64_t>(std::ceil(end / sample_time)) + 1;
  const int64_t stride = std::max<int64_t>(1, (samples + 999999) / 1000000);
  for (int64_t k = 0; k < samples; k += stride) {
    const double t = static_cast<double>(k) * sample_time;
    if (!(t < end)) break;
    if (!holds(signal(t))) return t;
  }
  return std::nullopt;
}

/// Throws InputError at parent's `key` unless the rock stiffness `eps` stays in [0, 1e12] Pa at every
/// sample before `end` (FirstSampleBreaking): the intrinsic specific energy (3.22) of a rock is
/// positive (a negative one drills with a negative weight on bit), and the hardest rocks' are of
/// order 1e9 Pa (1e30 drilled the hook to -2.7e6 m with exit 0). For every place a job sets one: a
/// simulate scenario, a scenario switch's value, a tune scenario.
void CheckRockStiffness(const JobTable& parent, std::string_view key, const sim::Signal& eps, double sample_time,
                        double end);

/// The help text for the signal syntax, shared by every subcommand's --help.
std::string_view SignalHelp();

}  // namespace derrick::app
