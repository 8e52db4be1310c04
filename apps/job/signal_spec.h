#pragma once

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

/// The help text for the signal syntax, shared by every subcommand's --help.
std::string_view SignalHelp();

}  // namespace derrick::app
