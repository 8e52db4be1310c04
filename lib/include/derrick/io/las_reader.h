#pragma once

// LAS 2.0 (Canadian Well Logging Society Log ASCII Standard) import: depth- or time-indexed well
// logs, read into derrick::io::Dataset with every curve converted to SI. There is no LAS library in
// Debian, so this parser is derrick's own; fuzz/las_fuzz.cc fuzzes it (DESIGN.md §2).
//
// Usage:
//
//   const io::Dataset log = io::ReadLas("58-32_surface.las");
//   const io::Channel& wob = log.Find("WOB");   // N, whatever ~C said (KLB, kN, ...)
//   // log.index: metres for a DEPT/DEPTH log (kDepth), seconds for TIME/ETIM (kTime)
//   // log.name: the ~W WELL value
//
// What is read, section by section (a section starts with '~' and its first letter names it):
//
//   ~V   VERS must be 2.0. WRAP must be NO: wrapped files (WRAP YES, one row over several lines)
//        are rejected with "wrapped LAS files are not supported". Both lines are required.
//   ~W   NULL: the value that marks a missing sample (commonly -999.25); without it no value is
//        null. WELL: becomes Dataset::name (the stem of `source` when WELL is empty). STRT, STOP,
//        STEP and the rest are not used: the ~A rows are the truth, and sample_time is found from
//        them.
//   ~C   One curve per line, `MNEM.UNIT  API CODE : DESCRIPTION`, in column order. The unit is
//        what follows the first '.' up to the first space or tab ("DEPT.M", "WOB.KLB"); "DEPT .M"
//        and "GR  .GAPI" have spaces before the dot, which is fine; "TENS.  :" has no unit and
//        its values are kept as written, with Channel::unit "". Units go through
//        units::LookupUnit (case-insensitive, so "KLB", "RPM", "PSI", "FT/HR" work). The first
//        curve is the index: DEPT or DEPTH in a unit of length gives IndexKind::kDepth in metres,
//        TIME or ETIM in a unit of time gives kTime in seconds; any other first mnemonic is
//        read by its unit (length or time). For the index curve only, "F" and "FEET" mean feet, as
//        North American LAS files write it ("DEPT.F"); elsewhere "F" stays unknown, since "TEMP.F"
//        is Fahrenheit. Every other curve becomes a Channel named by its mnemonic. LasOptions::
//        units replaces a curve's unit (and is the way to give one to a curve ~C leaves without);
//        a unit LookupUnit does not know is an InputError unless LasOptions::skip_unknown_units
//        keeps the curve unconverted (never for the index). Dataset::index_name is the index
//        curve's mnemonic and index_source_unit its unit as written; Dataset::Column finds the
//        index by that name like any curve ("DEPT").
//   ~P, ~O, and any other section are skipped.
//   ~A   The data, last in the file: one row per line, as many space- or tab-separated numbers as
//        ~C has curves. A value equal to NULL becomes NaN (compared as numbers, so -999.2500
//        matches -999.25). The index must not be NULL and must be strictly monotonic; a log
//        recorded upwards (decreasing depth) is reversed, so that the Dataset index still
//        increases (Dataset::Validate).
//
// Lines starting with '#' are comments anywhere; blank lines are skipped; line ends may be LF or
// CRLF, and a leading UTF-8 byte order mark is ignored. Header lines are split
// as the standard says: mnemonic up to the first '.', unit up to the next space, value up to the
// last ':', then the description.
//
// sample_time: for a time index whose rows are uniform (io::UniformStep, uniform_step.h), that spacing;
// otherwise 0.
//
// Errors: anything wrong throws derrick::InputError starting with "<source>:<line>:<column>: "
// (1-based; the column counts bytes) or, for what is missing from the whole file,
// "<source>:<line>: " at the line where it was needed. The message names the curve where there is
// one and says what was expected: a missing ~V, ~C or ~A section (or VERS, WRAP), a version other
// than 2.0, WRAP YES, a header line without a '.', a duplicate curve mnemonic, an unknown unit, a
// LasOptions::units key that names no curve, an
// index curve that is neither depth nor time, an ~A line with the wrong number of values (naming
// the curves that have no data on it), a truncated last line, a non-numeric or non-finite value
// (or one that overflows in SI),
// an ~A section without rows, a NULL, duplicate or non-monotonic index, a section after ~A.
//
// Not supported: LAS 1.2 and 3.0, wrapped files, text (non-numeric) curves, ~A rows delimited by
// commas. The whole file is held in memory.

#include <filesystem>
#include <map>
#include <string>
#include <string_view>

#include "derrick/io/dataset.h"

namespace derrick::io {

struct LasOptions {
  /// Curve mnemonic (as ~C spells it, case-sensitive) -> unit spelling of derrick/units/units.h,
  /// replacing the unit ~C gives: for a curve whose unit is missing, wrong or unknown ("GAS.EUC").
  /// The values are converted from this unit. The index curve may be given one too (it must still
  /// be a length or a time). A key that names no curve of ~C is an InputError, so that a typo
  /// does not go unnoticed.
  std::map<std::string, std::string> units;
  /// false: a curve whose unit units::LookupUnit does not know is an InputError naming it. true:
  /// such a curve is kept with its values as written, unit "" and source_unit the file's spelling
  /// (Channel::unit_unknown). The index curve's unit must always be known.
  bool skip_unknown_units = false;
};

/// Reads the LAS 2.0 file at `path` (see the file comment). `source` in messages and in
/// Dataset::source is `path`. Throws InputError if the file cannot be read or is not a valid
/// unwrapped LAS 2.0 log.
Dataset ReadLas(const std::filesystem::path& path, const LasOptions& options = {});

/// The same, from text already in memory. `source` names the text in messages and in
/// Dataset::source (a path, "stdin", a test fixture's name). Never reads or writes files.
Dataset ParseLas(std::string_view text, const std::string& source, const LasOptions& options = {});

}  // namespace derrick::io
