#pragma once

// WITSML 1.4.1.x log import: the <logs> XML documents that rig sites and data stores (e.g. the
// Equinor Volve data village) export, read into derrick::io::Dataset.
//
// Usage:
//
//   const std::vector<io::Dataset> logs = io::ReadWitsmlLogs("F-4_GenTime_time_log.xml");
//   const io::Dataset& log = logs.front();        // one Dataset per <log>, in document order
//   const io::Channel& wob = log.Find("WOB");     // values in N, whatever the file used
//   // log.index: seconds since the first row (time logs) or metres (depth logs)
//
// What is read from each <log> (element names are matched without their namespace prefix, so
// both <log> and <witsml:log> work):
//
//   Dataset.name        "nameWell/nameWellbore/name", leaving out the parts that are absent.
//   Dataset.source      "<source>:<name>", then, in parentheses, the start time of a date-time log
//                       ("t = 0 at 2016-10-07T05:23:24.000Z") and the non-numeric curves that were
//                       left out ("skipped non-numeric curves: Time"), so that a message built
//                       from `source` tells the user what is missing and why.
//   index_kind          from <indexType>: "measured depth", "vertical depth", "length" -> kDepth
//                       (metres); "date time" -> kTime, ISO 8601 timestamps turned into seconds
//                       since the first row; "elapsed time" -> kTime (seconds). Without
//                       <indexType> it is inferred from the index curve (a date-time curve, or a
//                       unit of length or time). "other" is rejected: derrick cannot give it a
//                       physical meaning.
//   index_name          <indexCurve> (without one, the first column of <mnemonicList>).
//   channels            every other column of <logData>, in <mnemonicList> order, named by its
//                       mnemonic, converted to SI with units::LookupUnit (unit = the SI unit,
//                       source_unit = the file's spelling). A <logCurveInfo> whose <typeLogData>
//                       is "string", "date time" or "boolean" is not numeric: its column is
//                       skipped (and listed in `source`, see above). Curves that are described in
//                       <logCurveInfo> but have no column in <logData> are ignored.
//   null values         an empty field, or a field equal to the curve's <nullValue> (falling back
//                       to the log's <nullValue>), becomes NaN. So does a literal "NaN".
//   sample_time         for a time log whose rows are uniformly spaced (io::UniformStep),
//                       that spacing; otherwise 0.
//
// Units: <unitList> gives the unit of each column; where it is absent the <logCurveInfo> <unit> is
// used, and where both are present they must agree. WITSML spells rotary speed "c/s" (cycles per
// second) and units.h reads it, like "Hz", as 2*pi rad/s.
//
// Logs recorded upwards declare <direction>decreasing</direction>; their rows must then strictly
// decrease, and they are reversed so that the Dataset index still increases (Dataset::Validate).
// With any other direction the index must strictly increase.
//
// Errors: anything wrong with the document throws derrick::InputError whose message starts with
// "<source>:<line>:<column>: " (1-based; the column counts bytes) at the offending element or
// field, says what is wrong and what was expected: not XML or truncated, no <log>, no curve list,
// a row with the wrong number of fields, a non-numeric value in a numeric curve, an unknown unit, a
// missing, duplicate or decreasing index, an unreadable timestamp, ...
//
// Unknown units: by default a curve whose unit units.h does not know (Volve files use "ohm.m",
// "Euc", "A", "J" and "s/m", for example) is an InputError naming the curve, because silently
// mixing converted and unconverted curves is how a psi column ends up read as Pa. Set
// WitsmlOptions::skip_unknown_units to keep such curves with their values as written, unit ""
// and source_unit the file's spelling (Channel::unit_unknown), or WitsmlOptions::units to give
// the curve a unit. The index curve's unit must always be known. Dataset::index_source_unit is the
// index curve's unit as written, and Dataset::Column finds the index by its mnemonic.
//
// The whole document is held in memory (pugixml DOM); a 20 MB export needs about 3x that. Time
// stamps are read as UTC when they carry no offset; the index is relative, so only a log mixing
// stamps with and without offsets would be affected.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "derrick/io/dataset.h"

namespace derrick::io {

struct WitsmlOptions {
  /// false: a curve with a unit units::LookupUnit does not know is an InputError naming the curve.
  /// true: such a curve is kept unconverted, with unit "" and source_unit as written in the file
  /// (Channel::unit_unknown).
  bool skip_unknown_units = false;
  /// Curve mnemonic -> unit spelling of derrick/units/units.h, replacing the unit the file gives
  /// (<unitList> / <logCurveInfo>), in every log of the document that has the curve; the values
  /// are converted from this unit. For a curve whose unit the file gets wrong or derrick does not
  /// know. A key that no log has is an InputError, so that a typo does not go unnoticed.
  std::map<std::string, std::string> units;
};

/// Reads every <log> of the WITSML 1.4.1.x document at `path`, in document order. Throws
/// InputError if the file cannot be read or the document is not a valid log export (see above);
/// `source` in messages and datasets is `path`.
std::vector<Dataset> ReadWitsmlLogs(const std::filesystem::path& path,
                                    const WitsmlOptions& options = {});

/// The same, from text already in memory. `source` names the text in messages and in
/// Dataset::source (a path, a URL, "stdin"). Never reads or writes files.
std::vector<Dataset> ParseWitsmlLogs(std::string_view xml, const std::string& source,
                                     const WitsmlOptions& options = {});

}  // namespace derrick::io
