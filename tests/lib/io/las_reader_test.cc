#include "derrick/io/las_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "support/unit_constants.h"

#include <catch2/catch.hpp>

#include "derrick/input_error.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

using testing::kFt;
using testing::kKlb;
using testing::kRel;
using testing::kRpm;

// A complete LAS 2.0 depth log: all four required sections, ~P and ~O to be skipped, comments,
// a NULL in a data row, units in ft, klb, rpm and one curve without a unit.
const std::string kLog = R"(# written by hand for derrick's tests
~VERSION INFORMATION
 VERS.                  2.0 : CWLS LOG ASCII STANDARD - VERSION 2.0
 WRAP.                   NO : ONE LINE PER DEPTH STEP
~WELL INFORMATION
#MNEM.UNIT       DATA                    DESCRIPTION
 STRT.FT        1000.0 : START DEPTH
 STOP.FT        1002.0 : STOP DEPTH
 STEP.FT           1.0 : STEP
 NULL.         -999.25 : NULL VALUE
 WELL.   FORGE 58-32: A : WELL
 DATE.   13-DEC-86 12:30 : LOG DATE
~CURVE INFORMATION
 DEPT.FT                 : 1  DEPTH
 WOB .KLB                : 2  WEIGHT ON BIT
 RPM .RPM                : 3  ROTARY SPEED
 GR  .                   : 4  NO UNIT
~PARAMETER INFORMATION
 BHT .DEGC   35.5000 : BOTTOM HOLE TEMPERATURE
~OTHER
 free text, with a . and a : in it
~A  DEPT     WOB      RPM   GR
1000.0   25.0   120.0   1.5
1001.0   -999.25  60.0  2.5
  1002.0	30.0   90.0   -999.2500
)";

// 1-based number of the first line of `text` that contains `part`: the fixture's line numbers,
// counted here rather than by hand.
size_t LineOf(const std::string& text, const std::string& part) {
  const size_t at = text.find(part);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// kLog with the first occurrence of `from` replaced by `to`.
std::string Edited(const std::string& from, const std::string& to, const std::string& text = kLog) {
  std::string out = text;
  const size_t at = out.find(from);
  REQUIRE(at != std::string::npos);
  out.replace(at, from.size(), to);
  return out;
}

std::string At(size_t line) { return "t.las:" + std::to_string(line) + ":"; }

// "t.las:<line>:<column>:" of the byte `offset` past the first `needle` in `text`, counted here.
std::string AtPos(const std::string& text, const std::string& needle, size_t offset = 0) {
  size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  at += offset;
  const size_t newline = text.rfind('\n', at);
  const size_t line_start = newline == std::string::npos ? 0 : newline + 1;
  const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  return At(line) + std::to_string(at - line_start + 1) + ":";
}

TEST_CASE("LAS 2.0 depth log: sections, NULL, units to SI", "[io][las]") {
  const Dataset d = ParseLas(kLog, "t.las");
  CHECK(d.name == "FORGE 58-32: A");  // the value ends at the last colon
  CHECK(d.source == "t.las");
  CHECK(d.index_kind == IndexKind::kDepth);
  CHECK(d.index_name == "DEPT");
  CHECK(d.index_unit == "m");
  REQUIRE(d.rows() == 3);
  CHECK(d.index[0] == Approx(1000.0 * kFt).epsilon(kRel));
  CHECK(d.index[2] == Approx(1002.0 * kFt).epsilon(kRel));
  CHECK(d.sample_time == 0.0);

  REQUIRE(d.channels.size() == 3);
  const Channel& wob = d.Find("WOB");
  CHECK(wob.unit == "N");
  CHECK(wob.source_unit == "KLB");
  CHECK(wob.values[0] == Approx(25.0 * kKlb).epsilon(kRel));
  CHECK(std::isnan(wob.values[1]));
  CHECK(wob.values[2] == Approx(30.0 * kKlb).epsilon(kRel));
  const Channel& rpm = d.Find("RPM");
  CHECK(rpm.unit == "rad/s");
  CHECK(rpm.values[1] == Approx(60.0 * kRpm).epsilon(kRel));
  const Channel& gr = d.Find("GR");
  CHECK(gr.unit.empty());
  CHECK(gr.values[0] == 1.5);
  CHECK(std::isnan(gr.values[2]));  // -999.2500 equals NULL as a number
}

TEST_CASE("LAS index curve as a column: DEPT by its name, with its unit", "[io][las]") {
  const Dataset d = ParseLas(kLog, "t.las");
  CHECK(d.index_source_unit == "FT");
  const Channel dept = d.Column("DEPT");
  CHECK(dept.name == "DEPT");
  CHECK(dept.unit == "m");
  CHECK(dept.source_unit == "FT");
  CHECK(dept.values == d.index);
  CHECK(d.Column("RPM").values == d.Find("RPM").values);  // a channel is itself (RPM: no NaN to compare)
  // Find is for channels: it says where DEPT went instead of "no channel".
  CHECK_THROWS_WITH(d.Find("DEPT"), Contains("t.las") && Contains("'DEPT' is the index"));
  CHECK_THROWS_WITH(d.Column("DEPTH"), Contains("no channel 'DEPTH'") && Contains("index: DEPT"));
}

TEST_CASE("LAS units map and unknown units: replaced, kept unconverted, or an error naming the curve",
          "[io][las]") {
  const std::string gas = Edited(" GR  .                   : 4  NO UNIT", " GR  .EUC                : 4  GAS COUNTS");
  // By default an unknown unit is an error at the unit, naming the curve and how to give one.
  CHECK_THROWS_WITH(ParseLas(gas, "t.las"), Contains(AtPos(gas, "EUC")) && Contains("curve 'GR'") &&
                                               Contains("'EUC'") && Contains("units = {GR"));
  // Kept unconverted: values as written, the file's spelling recorded.
  const Dataset kept = ParseLas(gas, "t.las", {.skip_unknown_units = true});
  CHECK(kept.Find("GR").unit_unknown());
  CHECK(kept.Find("GR").source_unit == "EUC");
  CHECK(kept.Find("GR").values[0] == 1.5);
  CHECK(kept.Find("WOB").values[0] == Approx(25.0 * kKlb).epsilon(kRel));
  // Given a unit, the curve is converted from it; a known unit can be replaced too (WOB logged in
  // kN although ~C says KLB), and so can the index's.
  const Dataset given = ParseLas(gas, "t.las", {.units = {{"GR", "%"}, {"WOB", "kN"}, {"DEPT", "m"}}});
  CHECK(given.Find("GR").unit == "1");
  CHECK(given.Find("GR").values[0] == Approx(0.015).epsilon(kRel));
  CHECK(given.Find("WOB").source_unit == "kN");
  CHECK(given.Find("WOB").values[0] == Approx(25.0e3).epsilon(kRel));
  CHECK(given.index[0] == 1000.0);
  // A key that names no curve, and an index that is still no length or time.
  CHECK_THROWS_WITH(ParseLas(kLog, "t.las", {.units = {{"ROP", "ft/h"}}}),
                    Contains(At(LineOf(kLog, "~A"))) && Contains("'ROP'") && Contains("DEPT"));
  CHECK_THROWS_WITH(ParseLas(kLog, "t.las", {.units = {{"DEPT", "klb"}}}), Contains("'DEPT' is the index"));
  // The index's unit must be known even when the others may be kept unconverted.
  const std::string odd_index = Edited(" DEPT.FT ", " DEPT.XX ");
  CHECK_THROWS_WITH(ParseLas(odd_index, "t.las", {.skip_unknown_units = true}),
                    Contains(AtPos(odd_index, "XX")) && Contains("'XX'"));
}

TEST_CASE("LAS time log: TIME in s gives kTime with its sample time, ETIM in min", "[io][las]") {
  const std::string time_log = Edited(" DEPT.FT ", " TIME.S  ");
  const Dataset t = ParseLas(time_log, "t.las");
  CHECK(t.index_kind == IndexKind::kTime);
  CHECK(t.index_unit == "s");
  CHECK(t.index[0] == 1000.0);
  CHECK(t.sample_time == Approx(1.0).epsilon(1e-12));

  const Dataset e = ParseLas(Edited(" DEPT.FT ", " ETIM.MIN"), "t.las");
  CHECK(e.index_kind == IndexKind::kTime);
  CHECK(e.index[1] == Approx(1001.0 * 60.0).epsilon(kRel));
  CHECK(e.sample_time == Approx(60.0).epsilon(1e-12));
}

TEST_CASE("LAS depth in F (feet, on the index only) and upward logs reversed", "[io][las]") {
  const Dataset f = ParseLas(Edited(" DEPT.FT ", " DEPT.F  "), "t.las");
  CHECK(f.index[0] == Approx(1000.0 * kFt).epsilon(kRel));

  std::string up = Edited("1000.0   25.0", "1002.0   25.0");
  up = Edited("  1002.0\t30.0", "  1000.0\t30.0", up);
  const Dataset d = ParseLas(up, "t.las");
  REQUIRE(d.rows() == 3);
  CHECK(d.index[0] == Approx(1000.0 * kFt).epsilon(kRel));
  CHECK(d.Find("WOB").values[0] == Approx(30.0 * kKlb).epsilon(kRel));  // the last row comes first
  CHECK(d.Find("WOB").values[2] == Approx(25.0 * kKlb).epsilon(kRel));
}

TEST_CASE("LAS with a UTF-8 byte order mark", "[io][las]") {
  CHECK(ParseLas("\xEF\xBB\xBF" + kLog, "t.las").rows() == 3);
}

TEST_CASE("LAS without WELL is named after the source, without NULL nothing is null", "[io][las]") {
  std::string text = Edited(" WELL.   FORGE 58-32: A : WELL\n", "");
  text = Edited(" NULL.         -999.25 : NULL VALUE\n", "", text);
  const Dataset d = ParseLas(text, "/logs/well_7.las");
  CHECK(d.name == "well_7");
  CHECK(d.Find("WOB").values[1] == Approx(-999.25 * kKlb).epsilon(kRel));
}

TEST_CASE("LAS errors name the line, the column, the curve and what was expected", "[io][las]") {
  SECTION("missing ~V") {
    const std::string text = kLog.substr(kLog.find("~WELL"));
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "~A"))) && Contains("~V"));
  }
  SECTION("missing ~C") {
    const std::string text = Edited("~CURVE INFORMATION", "~PARAMETER");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "~A"))) && Contains("~C"));
  }
  SECTION("missing ~A") {
    const std::string text = kLog.substr(0, kLog.find("~A"));
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains("t.las:") && Contains("without an ~A section"));
  }
  SECTION("version other than 2.0") {
    const std::string text = Edited("2.0 : CWLS", "1.2 : CWLS");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(AtPos(text, "1.2 : CWLS")) && Contains("'1.2'"));
  }
  SECTION("wrapped") {
    const std::string text = Edited("NO : ONE LINE", "YES : ONE LINE");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"),
                      Contains(At(4)) && Contains("wrapped LAS files are not supported"));
  }
  SECTION("no WRAP line") {
    const std::string text = Edited(" WRAP.                   NO : ONE LINE PER DEPTH STEP\n", "");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains("WRAP"));
  }
  SECTION("wrong number of values on an ~A line") {
    const std::string text = Edited("1001.0   -999.25  60.0  2.5", "1001.0   -999.25  60.0");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "1001.0"))) && Contains("expected 4 values") &&
                                                   Contains("found 3") && Contains("'GR'"));
    const std::string more = Edited("1001.0   -999.25  60.0  2.5", "1001.0   -999.25  60.0  2.5 7");
    CHECK_THROWS_WITH(ParseLas(more, "t.las"), Contains(AtPos(more, "2.5 7", 4)) && Contains("more than 4"));
  }
  SECTION("truncated file") {
    const std::string text = kLog.substr(0, kLog.rfind("90.0"));
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "  1002.0\t"))) &&
                                                   Contains("truncated file") && Contains("'RPM', 'GR'"));
  }
  SECTION("non-numeric value") {
    const std::string text = Edited("1001.0   -999.25", "1001.0   x12");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"),
                      Contains(AtPos(text, "x12")) && Contains("curve 'WOB'") && Contains("'x12'"));
    const std::string nan = Edited("120.0", "nan  ");
    CHECK_THROWS_WITH(ParseLas(nan, "t.las"), Contains("curve 'RPM'") && Contains("finite"));
  }
  SECTION("unknown unit") {
    const std::string text = Edited("WOB .KLB ", "WOB .KGLB");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"),
                      Contains(AtPos(text, "KGLB")) && Contains("curve 'WOB'") && Contains("'KGLB'"));
  }
  SECTION("a curve with no data: ~A without rows") {
    const std::string text = kLog.substr(0, kLog.find("1000.0   25.0"));
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "~A"))) && Contains("no data rows"));
  }
  SECTION("duplicate index") {
    const std::string text = Edited("1001.0   -999.25", "1000.0   -999.25");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(AtPos(text, "1000.0   -999.25")) &&
                                                   Contains("duplicate index") && Contains("'DEPT'"));
  }
  SECTION("index not monotonic") {
    const std::string text = Edited("  1002.0\t30.0", "  1000.5\t30.0");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(AtPos(text, "1000.5")) && Contains("decreases"));
  }
  SECTION("NULL index") {
    const std::string text = Edited("1001.0   -999.25", "-999.25   -999.25");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "-999.25   -999.25"))) && Contains("NULL"));
  }
  SECTION("index curve that is neither depth nor time") {
    const std::string text = Edited(" DEPT.FT ", " DEPT.S  ");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "DEPT.S"))) && Contains("'DEPT'"));
    const std::string gr = Edited(" DEPT.FT ", " GRX .   ");
    CHECK_THROWS_WITH(ParseLas(gr, "t.las"), Contains("no unit"));
  }
  SECTION("header line without a dot, duplicate curve, section after ~A, text before ~V") {
    const std::string nodot = Edited(" STEP.FT           1.0 :", " STEP FT 1 :");
    CHECK_THROWS_WITH(ParseLas(nodot, "t.las"), Contains(AtPos(nodot, "STEP FT")) && Contains("'.'"));
    const std::string dup = Edited(" GR  .  ", " WOB .  ");
    CHECK_THROWS_WITH(ParseLas(dup, "t.las"), Contains("second curve 'WOB'"));
    const std::string after = kLog + "~O\n";
    CHECK_THROWS_WITH(ParseLas(after, "t.las"), Contains(At(LineOf(after, "~O\n"))) && Contains("last section"));
    CHECK_THROWS_WITH(ParseLas("hello\n" + kLog, "t.las"), Contains("t.las:1:1:") && Contains("~V"));
  }
  SECTION("a value that overflows in SI") {
    const std::string text = Edited("1000.0   25.0", "1000.0   1e306");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(AtPos(text, "1e306")) && Contains("out of range"));
  }
  SECTION("empty file and bad NULL") {
    CHECK_THROWS_WITH(ParseLas("\n# only a comment\n", "t.las"), Contains("t.las") && Contains("empty"));
    const std::string text = Edited("-999.25 : NULL", "none : NULL");
    CHECK_THROWS_WITH(ParseLas(text, "t.las"), Contains(At(LineOf(text, "NULL."))) && Contains("'none'"));
  }
}

TEST_CASE("LAS with many curves and a short first row is a value-count error", "[io][las]") {
  // Memory reserved for the rows must follow the data, not the curve count times the file size.
  std::string text = "~V\n VERS. 2.0 :\n WRAP. NO :\n~C\n DEPT.M :\n";
  for (int k = 0; k < 20000; ++k) text += " C" + std::to_string(k) + ". :\n";
  text += "~A\n1\n" + std::string(100000, '\n') + "2\n";
  CHECK_THROWS_WITH(ParseLas(text, "wide.las"), Contains("expected 20001 values"));
}

TEST_CASE("ReadLas reads a file, a missing file is an InputError naming it", "[io][las]") {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "derrick_las_reader_test.las";
  {
    std::ofstream out(path, std::ios::binary);
    // CRLF line ends, as LAS files from Windows loggers have.
    for (char c : kLog) {
      if (c == '\n') out << '\r';
      out << c;
    }
  }
  const Dataset d = ReadLas(path);
  std::filesystem::remove(path);
  CHECK(d.rows() == 3);
  CHECK(d.Find("GR").values[1] == 2.5);
  CHECK_THROWS_WITH(ReadLas("/nonexistent/derrick.las"), Contains("/nonexistent/derrick.las"));
}

}  // namespace
}  // namespace derrick::io
