#pragma once

// The figures a drilling engineer reads off a stick-slip record, for measured and simulated bit
// speeds alike: the stick-slip period, the fraction of time stuck, and the mean peak bit speed.
//
// Cycles are counted between upward crossings of the record's mean bit speed, with a hysteresis
// of a tenth of its standard deviation so that noise near the mean does not count as a cycle; the
// period is the mean time between crossings, and each cycle's peak is its maximum.

#include <vector>

namespace derrick::identification {

struct LimitCycleStats {
  int cycles = 0;              ///< complete cycles (between two upward crossings)
  double period_s = 0;         ///< mean cycle duration, s (NaN without a complete cycle)
  double stick_fraction = 0;   ///< samples with |ω_b| < stick_threshold
  double mean_peak = 0;        ///< mean of the cycles' maxima, rad/s (NaN without a complete cycle)
  double mean = 0;             ///< mean bit speed, rad/s
};

/// Throws InputError for sample_time ≤ 0, stick_threshold < 0 or fewer than 3 samples.
LimitCycleStats MeasureLimitCycle(const std::vector<double>& bit_speed, double sample_time, double stick_threshold,
                                  int skip = 0);

}  // namespace derrick::identification
