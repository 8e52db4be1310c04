#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace derrick::io {

/// One logged signal: a name, its unit, and one value per row. Values are SI after import
/// (`unit` is then the SI unit, e.g. "N" for a column logged in klb); `source_unit` keeps the
/// spelling the file used. A missing sample (a LAS/WITSML null value, an empty CSV cell) is NaN
/// until preprocessing removes or interpolates it.
struct Channel {
  std::string name;
  std::string unit;         ///< SI unit of `values` ("1" dimensionless, "" unknown/unitless)
  std::string source_unit;  ///< as written in the file
  std::vector<double> values;
};

/// What the rows of a dataset are indexed by.
enum class IndexKind {
  kTime,    ///< seconds (SI); uniform when sample_time > 0
  kDepth,   ///< metres (SI), e.g. a LAS or WITSML depth log
  kSample,  ///< plain row numbers 0, 1, 2, ... with a sample time given separately (or none)
};

/// A table of logged channels sharing one index (DESIGN.md §1, lib/io): what every importer
/// (CSV, MATLAB .mat, LAS 2.0, WITSML 1.4.1.x) returns and what preprocessing and identification
/// take. Plain data: copy it freely.
///
/// Invariants (Validate() checks them): every channel has index.size() values; the index is
/// strictly increasing and finite; channel names are unique and non-empty.
struct Dataset {
  std::string name;    ///< e.g. the file's base name, or the log's name in a WITSML file
  std::string source;  ///< where it came from (path, "path:log name", "simulated: ..."), for messages
  IndexKind index_kind = IndexKind::kSample;
  std::string index_name = "sample";
  std::string index_unit = "1";     ///< SI: "s", "m" or "1"
  std::vector<double> index;        ///< one entry per row
  double sample_time = 0.0;         ///< s, > 0 when the rows are uniform in time; 0 = not uniform / unknown
  std::vector<Channel> channels;

  size_t rows() const { return index.size(); }
  /// The channel called `name`; throws InputError naming the dataset and listing its channels.
  const Channel& Find(const std::string& name) const;
  Channel& Find(const std::string& name);
  /// Its position, or -1.
  int IndexOf(const std::string& name) const;
  /// Throws InputError (naming `source`) if an invariant does not hold.
  void Validate() const;
};

}  // namespace derrick::io
