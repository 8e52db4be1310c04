#pragma once

// Whether the rows of a time index are uniformly spaced, and their step. Every importer (CSV,
// LAS, WITSML, MAT) sets Dataset::sample_time with it and the performance measures
// (derrick/metrics/performance.h) check their samples with it, so a log is uniform for all of
// them or for none.
//
//   data.sample_time = io::UniformStep(data.index);           // the step, or 0 = not uniform
//
//   const io::StepSpacing s = io::MeasureStepSpacing(t);       // to say where it is not
//   if (!s.uniform()) throw InputError("row " + std::to_string(s.departure) + " ...");
//
// The step is the mean step (t.back() − t.front())/(n − 1), not the first one: a time column
// written in decimal carries a rounding error in every value, and the mean over n − 1 steps
// averages it out where the first step keeps all of it. The rows are uniform when that mean is
// positive and finite and every step t[k] − t[k−1] is within kUniformStepTolerance of it,
// relative.
//
// Why 1e-6. It accepts what a uniformly sampled log really looks like: times computed as t0 + k·dt
// in double (the step's error is about k·1e-16 of dt, far below it for any log that fits in
// memory), or read from decimal text that is exact to the sampling (0.010, 0.020, ...). It
// rejects a logger's jitter (1e-4 and more), which identification would otherwise read as a
// wrong sample time. A log with time stamps rounded coarser than 1e-6 of a step is reported as not
// uniform: give its sample time, or resample it (io::Resample).
//
// Misuse: the index must be in one unit (seconds after import); a depth index can be uniform too,
// but Dataset::sample_time is for time.

#include <cstddef>
#include <span>

namespace derrick::io {

/// Steps within this fraction of the mean step count as equal (see the file comment).
inline constexpr double kUniformStepTolerance = 1e-6;

/// How the rows of an index are spaced, as MeasureStepSpacing finds it.
struct StepSpacing {
  /// The mean step (t.back() − t.front())/(n − 1); 0 for fewer than two rows. May be ≤ 0 or not
  /// finite for an index that does not increase or holds an infinity.
  double step = 0.0;
  /// The first row k ≥ 1 whose step t[k] − t[k−1] is off `step` by more than kUniformStepTolerance
  /// of it (a NaN row is off); 0 when there is none, or when `step` is not positive and finite.
  std::size_t departure = 0;

  /// A positive, finite mean step that every step agrees with. False for fewer than two rows:
  /// one row has no step.
  bool uniform() const;
};

/// The spacing of `index` (any length, including 0 and 1). Never throws.
StepSpacing MeasureStepSpacing(std::span<const double> index);

/// MeasureStepSpacing(index).step when the rows are uniform, else 0: what Dataset::sample_time
/// holds (0 = not uniform or unknown).
double UniformStep(std::span<const double> index);

}  // namespace derrick::io
