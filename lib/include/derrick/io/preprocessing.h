#pragma once

// Preparing imported logs for identification and fitting: cut a window, remove offsets and
// trends, put the rows on a uniform grid, deal with missing samples, and join experiments.
//
// Usage, e.g. for a depth window of a rig log before a fit:
//
//   io::Dataset log = io::ReadCsvDataset("well.csv", options);        // may contain NaN
//   log = io::SelectSegment(log, 500.0, 900.0);                       // metres, inclusive
//   log = io::HandleNulls(log, io::NullPolicy::kInterpolate);         // every channel
//   log = io::Resample(log, 0.3048);                                  // uniform 1 ft grid
//   log = io::Detrend(log, {"weight on bit"}, io::DetrendMode::kLinear);
//
//   // Several runs of one experiment, as MATLAB's merge(iddata):
//   const io::MergedDataset all = io::Merge({run1, run2, run3});
//   // all.data has the rows of run1, then run2, then run3; all.experiment_starts = {0, n1, n1 + n2}
//
// Every function takes a Dataset by const reference and returns a new one (the input is not
// changed), checks the input with Dataset::Validate(), and throws derrick::InputError naming the
// dataset's `source`, the channel and the row where that applies. Rows are numbered from 1 in
// messages, as in the importers. Channel lists name channels by Channel::name; an unknown name is
// an InputError listing the channels. The index is never a channel and is never changed by
// Detrend or HandleNulls.
//
// NaN is a missing sample throughout (an importer's null value). Order matters: Detrend and
// Resample carry NaN through (Detrend ignores it when fitting), so handle nulls first when a
// complete signal is needed.

#include <cstddef>
#include <string>
#include <vector>

#include "derrick/io/dataset.h"

namespace derrick::io {

/// The rows whose index lies in [from, to] (inclusive; in the index's SI unit: s, m, or row number
/// for kSample). The index values and sample_time are kept, so a segment still knows where it
/// came from. Throws InputError if from > to, either is NaN, or no row falls in the range (the
/// message gives the dataset's index range).
Dataset SelectSegment(const Dataset& data, double from, double to);

enum class DetrendMode {
  kMean,    ///< subtract the mean
  kLinear,  ///< subtract the least-squares line a + b * index
};

/// Removes the mean or the least-squares straight line (against the index, as MATLAB's detrend on
/// iddata) from each of `channels` (empty = every channel); the others are copied unchanged. NaN
/// samples are left out of the fit and stay NaN. Throws InputError for an unknown channel, or one
/// with no finite sample (kMean) or fewer than two (kLinear).
Dataset Detrend(const Dataset& data, const std::vector<std::string>& channels, DetrendMode mode);

/// Linear interpolation of every channel onto the uniform grid index[0], index[0] + step, ...,
/// up to the last index (included when it falls on the grid, to within 1e-9 step). A grid point
/// that coincides with a row takes that row's value; between two rows the value is interpolated,
/// and is NaN when either neighbour is NaN. sample_time becomes `step` for a time index and 0 for
/// a depth index. A kSample index is renumbered 0, 1, 2, ... (rows of the new grid) and its
/// sample_time multiplied by `step` (a step of 2 keeps every other sample, at twice the period).
/// Throws InputError if step is not finite and > 0, the dataset has no rows, or the grid would
/// have more than 1e8 rows (a step given in the wrong unit, usually).
Dataset Resample(const Dataset& data, double step);

enum class NullPolicy {
  kRemoveRows,   ///< drop every row where one of the channels is NaN
  kInterpolate,  ///< linear in the index between the nearest samples; held at the ends
  kFail,         ///< throw, naming the first NaN's row and channel
};

/// Applies `policy` to the NaN samples of `channels` (empty = every channel); the other channels
/// are not inspected (but rows removed by kRemoveRows are removed from them too).
///
/// kRemoveRows makes the rows non-uniform, so sample_time becomes 0 if any row was removed; prefer
/// kInterpolate for identification, which needs uniform samples. kInterpolate throws InputError
/// for a channel with no finite sample at all (there is nothing to interpolate from), and
/// kRemoveRows if no row is left. kFail throws on the NaN with the lowest row, the first such
/// channel in dataset order.
Dataset HandleNulls(const Dataset& data, NullPolicy policy, const std::vector<std::string>& channels = {});

/// Experiments joined end to end (see Merge).
struct MergedDataset {
  Dataset data;
  /// Row of `data` where each experiment starts: {0, rows of the first, ...}, one per experiment.
  /// Identification must not let a filter or a simulation run across these boundaries.
  std::vector<size_t> experiment_starts;
};

/// Concatenates experiments of the same signals, as MATLAB's merge(iddata): every dataset must
/// have the same index kind and unit and the same channel names with the same units (in any
/// order; the result uses the first dataset's order). Rows are appended in the given order.
///
/// The index: for a time or sample index whose experiments all share one sample_time > 0, the
/// rows are made uniform: index[0] of the first experiment plus k * sample_time (time), or 0, 1,
/// 2, ... (sample), and sample_time is kept. Otherwise (a depth index, or differing or unknown
/// sample times) each experiment keeps its index if it starts after the previous one ends (depth
/// windows of one well, say), and is shifted to start one mean step of the previous experiment (1
/// if that has a single row) after its end if not; sample_time is then 0. Throws InputError for
/// an empty list, an experiment without rows, or datasets that do not match, naming the
/// experiment (1-based) and what differs.
MergedDataset Merge(const std::vector<Dataset>& experiments);

}  // namespace derrick::io
