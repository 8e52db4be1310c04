#pragma once

// MATLAB .mat import (v4, v5 and, since Debian's matio is built with HDF5, v7.3) through matio,
// into derrick::io::Dataset.
//
// Usage:
//
//   io::MatOptions options;
//   options.index_variable = "t";                        // seconds unless units say otherwise
//   options.units = {{"wob", "klb"}, {"rpm", "rpm"}};    // .mat files carry no units
//   const io::Dataset log = io::ReadMatDataset("step_test.mat", options);
//   const io::Channel& wob = log.Find("wob");            // in N
//
// Which variables become channels:
//
//   - A real numeric vector (double, single, any integer class, or logical), row or column,
//     becomes one channel named like the variable.
//   - An N x k matrix becomes k channels name_1 ... name_k, one per column (N rows). A matrix is
//     never transposed: save signals as columns, as MATLAB's `[t u y]` does.
//   - A field of a 1x1 struct that is such a vector or matrix becomes "struct.field" (one level
//     deep, as Simulink's "structure with time" logs nest their signals).
//   - With `variables` empty, every such variable and struct field is read, except 1x1 scalars
//     (a sample time or a gain saved next to the signals is not a signal) and empty arrays; complex,
//     sparse, cell, char and object arrays and arrays of more than two dimensions are skipped.
//     With `variables` given, exactly those are read, in that order ("name" or "struct.field");
//     one that is missing, or is not a real non-sparse numeric vector or matrix, is an InputError.
//   - The channels appear in file order (or `variables` order); the index variable is never a
//     channel.
//
// All channels, and the index, must have the same number of rows: an InputError names the first
// variable that does not.
//
// The index: with `index_variable`, that vector is the index. Its unit comes from `units` and must
// be a time (-> IndexKind::kTime, in s) or a length (-> kDepth, in m); without a unit it is taken
// to be seconds. It must be strictly increasing. `sample_time` (s) is stored when given (> 0),
// otherwise inferred from a uniform time index (io::UniformStep). Without `index_variable` the
// index is the row number 0, 1, 2, ... (IndexKind::kSample) and `sample_time` is stored as given
// (0 = unknown).
//
// Units: `units` maps a variable (or a channel name such as "m_2" or "s.x", which takes precedence)
// to a spelling of derrick/units/units.h; the values are converted to SI and Channel::unit is the SI
// unit. Channels without an entry keep their values with unit "" (unknown). An unknown spelling, or
// an entry for a variable that is not read, is an InputError: a typo in a unit map should not go
// unnoticed.
//
// Errors: a missing or empty file, a file that is not a MAT file or holds no variables, and every
// problem above throw derrick::InputError naming the file and the variable. A truncated or
// corrupt file is refused before anything is read, with "the file is truncated or corrupt" and
// where it ends: matio itself reads a cut v4 or v5 file without complaint, returning the cut
// variable with bytes it never read and dropping the ones after it, so the reader first walks the
// file's element headers (v4, v5), or compares a v7.3 (HDF5) file's recorded end with its size. A
// cut that falls exactly between two variables of a v4 or v5 file leaves a complete, smaller file,
// which cannot be told from one saved with fewer variables.
// Dataset::name is the file's stem and Dataset::source its path; Dataset::index_source_unit is the
// index variable's entry in `units` ("" without one).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "derrick/io/dataset.h"

namespace derrick::io {

struct MatOptions {
  /// Variables to read, "name" or "struct.field"; empty: every real numeric vector or matrix
  /// (see above).
  std::vector<std::string> variables;
  /// The vector to use as the index; empty: the row number.
  std::string index_variable;
  /// s; 0 = not given. Must be >= 0.
  double sample_time = 0;
  /// variable (or channel) -> unit spelling, since .mat files carry none.
  std::map<std::string, std::string> units;
  /// A 1x1 numeric variable of the file that gives the sample time (s) or the sample rate (Hz), as
  /// a logger saves `Ts` or `fs` beside its signals; at most one, and not together with
  /// sample_time. "" = none.
  std::string sample_time_variable, sample_rate_variable;
};

/// Reads the .mat file at `path` into a Dataset as described above. Throws InputError.
Dataset ReadMatDataset(const std::filesystem::path& path, const MatOptions& options = {});

}  // namespace derrick::io
