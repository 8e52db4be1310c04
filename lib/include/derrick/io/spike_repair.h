#pragma once

// Spike repair for real records, preserving the integral of the signal.
//
// An encoder speed is the derivative of the angle the encoder measures: a glitch in the speed
// estimate (a dip to −263 rpm where the shaft never reverses, on the UFRJ stick-slip rig) is
// compensated in the angle, so the raw integral is the trustworthy quantity. Interpolating across
// such a glitch deletes its area and makes the twist of a string drift (by about 20 rad over the
// UFRJ record). RepairSpikes therefore replaces each spike by a smooth fill of the *same area*:
//
//   1. detection: a sample is flagged when it leaves the physical range [below, above], or when it
//      lies more than `threshold` robust standard deviations (1.4826·MAD) from the running median
//      of ±`window` samples (Hampel's identifier; threshold 0 switches it off);
//   2. each run of flagged samples is widened to the shoulders of its excursion (while the signal
//      keeps moving away from the run's neighbours, it is part of the glitch);
//   3. the segment [a, b] around the run is replaced by the straight line between its two outer
//      neighbours plus the constant that keeps Σ_{a..b} x unchanged; the segment is widened
//      symmetrically (up to `max_spread` samples) until the fill stays inside [below, above].
//
// The sum over every segment, and so the rectangle and trapezoid integrals of the whole signal, are
// kept to round-off (the neighbours outside each segment are not touched).

#include <limits>
#include <string>
#include <vector>

#include "derrick/io/dataset.h"

namespace derrick::io {

struct SpikeRepairOptions {
  double below = -std::numeric_limits<double>::infinity();  ///< physical lower limit (SI)
  double above = std::numeric_limits<double>::infinity();   ///< physical upper limit (SI)
  double threshold = 0.0;  ///< Hampel threshold in robust standard deviations; 0 = off
  int window = 25;         ///< Hampel half-window, samples
  int max_spread = 2000;   ///< the widest segment a repair may use, samples
};

/// One repaired segment: rows [first, last] were replaced; [run_first, run_last] were flagged.
struct SpikeSegment {
  int first = 0, last = 0;
  int run_first = 0, run_last = 0;
  double extreme = 0.0;  ///< the flagged value farthest from the fill, SI
  std::vector<double> original;  ///< rows [first, last] before the repair
  std::vector<double> repaired;  ///< and after it
  std::vector<double> index;     ///< their index values (the Dataset overload; empty otherwise)
};

struct SpikeRepairReport {
  std::string channel;
  int flagged_samples = 0;   ///< samples detected as spikes
  int repaired_samples = 0;  ///< samples replaced (the segments, shoulders and spread included)
  std::vector<SpikeSegment> segments;
  /// Segments whose fill could not be kept inside [below, above] within max_spread (their area is
  /// still kept: the integral is the measurement).
  int out_of_range = 0;
};

/// Repairs `x` in place. Throws InputError for a non-finite sample, below ≥ above, a negative
/// threshold or a window or max_spread < 1.
SpikeRepairReport RepairSpikes(std::vector<double>& x, const SpikeRepairOptions& options);

/// The same on one channel of a dataset (named in the report and in errors).
SpikeRepairReport RepairSpikes(Dataset& data, const std::string& channel, const SpikeRepairOptions& options);

}  // namespace derrick::io
