#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace derrick::io {

/// One logged signal: a name, its unit, and one value per row. Values are SI after import
/// (`unit` is then the SI unit, e.g. "N" for a column logged in klb); `source_unit` keeps the
/// spelling the file used. A missing sample (a LAS/WITSML null value, an empty CSV cell) is NaN
/// until preprocessing removes or interpolates it.
///
/// A unit the importer does not know (WITSML's "Euc", a CSV header's "(1 ft)") is an error by
/// default; an importer told to skip unknown units (CsvOptions, LasOptions and WitsmlOptions::
/// skip_unknown_units) keeps such a channel with its values as written, `unit` "" and
/// `source_unit` the file's spelling: unit_unknown() is then true, and a program must not use the
/// channel as a physical quantity (apps/job/experiment_spec.h: UseChannel refuses it).
struct Channel {
  std::string name;
  std::string unit;         ///< SI unit of `values` ("1" dimensionless, "" unknown/unitless)
  std::string source_unit;  ///< as written in the file
  std::vector<double> values;

  /// The file gave a unit that was not converted because derrick does not know it.
  bool unit_unknown() const { return unit.empty() && !source_unit.empty(); }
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
  bool generated = false;  ///< derrick simulated it (a prototype log), rather than reading a record
  std::string header_where;  ///< "path:line" of the line that names the columns and units (CSV), if one does
  IndexKind index_kind = IndexKind::kSample;
  std::string index_name = "sample";
  std::string index_unit = "1";     ///< SI: "s", "m" or "1"
  std::string index_source_unit;    ///< the index's unit as the file wrote it ("FT", "ms"); "" if none
  std::vector<double> index;        ///< one entry per row
  double sample_time = 0.0;         ///< s, > 0 when the rows are uniform in time; 0 = not uniform / unknown
  std::vector<Channel> channels;

  size_t rows() const { return index.size(); }
  /// The channel called `name`; throws InputError naming the dataset and listing its channels.
  const Channel& Find(const std::string& name) const;
  Channel& Find(const std::string& name);
  /// Its position, or -1.
  int IndexOf(const std::string& name) const;
  /// A column by the name the file gives it: a channel, or the index itself when `name` is
  /// index_name (a LAS log's DEPT, a WITSML <indexCurve>, a CSV index_column), returned as a
  /// Channel with unit index_unit and source_unit index_source_unit, so that a job can name the
  /// depth of a depth log like any curve. A copy: use Find for a channel in a loop. Throws
  /// InputError like Find, listing the index too.
  Channel Column(const std::string& name) const;
  /// Throws InputError (naming `source`) if an invariant does not hold.
  void Validate() const;
};

}  // namespace derrick::io
