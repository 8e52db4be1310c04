#include "derrick/io/witsml_reader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "skip.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

// Conversion factors written out from their definitions, not taken from units.h, so that a wrong
// table entry fails here: 1 c/s = 1 rev/s = 2*pi rad/s; 1 lbf = 1 lb * g with the international
// pound and standard gravity.
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kLbf = 0.45359237 * 9.80665;

// A depth log of 3 rows with one non-numeric (date time) curve, one null value and one empty
// field. Every element sits on its own line so that the expected line:column of an error can be
// read off the text: <data> rows are lines 17-19 and their fields start at column 7.
constexpr const char* kDepthLog = R"(<?xml version="1.0" encoding="UTF-8"?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
<log uidWell="W1" uidWellbore="B1" uid="L1">
<nameWell>Well A</nameWell>
<nameWellbore>Bore 1</nameWellbore>
<name>Ream</name>
<indexType>measured depth</indexType>
<indexCurve>DEPTH</indexCurve>
<nullValue>-999.25</nullValue>
<logCurveInfo uid="DEPTH"><mnemonic>DEPTH</mnemonic><unit>m</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="WOB"><mnemonic>WOB</mnemonic><unit>kN</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="RPM"><mnemonic>RPM</mnemonic><unit>c/s</unit><typeLogData>double</typeLogData></logCurveInfo>
<logCurveInfo uid="TIME"><mnemonic>TIME</mnemonic><unit>unitless</unit><typeLogData>date time</typeLogData></logCurveInfo>
<logData>
<mnemonicList>DEPTH,WOB,RPM,TIME</mnemonicList>
<unitList>m,kN,c/s,unitless</unitList>
<data>1000,12.5,2,2016-01-03T10:00:00.000Z</data>
<data>1000.5,-999.25,0.5,2016-01-03T10:00:01.000Z</data>
<data>1001.25,,1.5,2016-01-03T10:00:02.000Z</data>
</logData>
</log>
</logs>
)";

// `text` with the single occurrence of `from` replaced by `to`.
std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.replace(at, from.size(), to);
}

std::string ParseError(const std::string& xml, const WitsmlOptions& options = {}) {
  try {
    ParseWitsmlLogs(xml, "fixture.xml", options);
  } catch (const InputError& e) {
    return e.what();
  }
  FAIL("expected an InputError");
  return {};
}

TEST_CASE("WITSML depth log: names, index, SI values, nulls, skipped curves", "[io][witsml]") {
  const std::vector<Dataset> logs = ParseWitsmlLogs(kDepthLog, "fixture.xml");
  REQUIRE(logs.size() == 1);
  const Dataset& log = logs[0];
  CHECK(log.name == "Well A/Bore 1/Ream");
  CHECK_THAT(log.source, Contains("fixture.xml:Well A/Bore 1/Ream"));
  CHECK_THAT(log.source, Contains("skipped non-numeric curves: TIME"));
  CHECK(log.index_kind == IndexKind::kDepth);
  CHECK(log.index_name == "DEPTH");
  CHECK(log.index_unit == "m");
  CHECK(log.sample_time == 0.0);
  REQUIRE(log.rows() == 3);
  CHECK(log.index == std::vector<double>{1000.0, 1000.5, 1001.25});
  REQUIRE(log.channels.size() == 2);  // DEPTH is the index, TIME is not numeric

  const Channel& wob = log.Find("WOB");
  CHECK(wob.unit == "N");
  CHECK(wob.source_unit == "kN");
  CHECK(wob.values[0] == Approx(12.5e3).epsilon(1e-15));
  CHECK(std::isnan(wob.values[1]));  // the log's null value
  CHECK(std::isnan(wob.values[2]));  // an empty field

  const Channel& rpm = log.Find("RPM");
  CHECK(rpm.unit == "rad/s");
  CHECK(rpm.source_unit == "c/s");
  // 2 c/s = 4*pi rad/s; relative tolerance of a few ulps for the one multiplication.
  CHECK(rpm.values[0] == Approx(2.0 * kTwoPi).epsilon(1e-15));
  CHECK(rpm.values[1] == Approx(0.5 * kTwoPi).epsilon(1e-15));
  CHECK(rpm.values[2] == Approx(1.5 * kTwoPi).epsilon(1e-15));
  CHECK(log.IndexOf("TIME") == -1);
}

TEST_CASE("WITSML time logs: ISO 8601 stamps with offsets, per-curve nulls, elapsed time",
          "[io][witsml]") {
  const std::string xml = R"(<logs>
<log><name>T</name><indexType>date time</indexType><indexCurve>TIME</indexCurve>
<logCurveInfo><mnemonic>TIME</mnemonic><typeLogData>date time</typeLogData></logCurveInfo>
<logCurveInfo><mnemonic>HKLD</mnemonic><unit>klb</unit><nullValue>-1</nullValue></logCurveInfo>
<logData><mnemonicList>TIME,HKLD</mnemonicList><unitList>unitless,klb</unitList>
<data>2016-01-31T23:59:59.250Z,100</data>
<data>2016-02-01T01:00:00.750+01:00,-1</data>
<data>2016-01-31T19:00:03.250-05:00,200</data>
</logData></log>
<log><name>E</name><indexType>elapsed time</indexType><indexCurve>T</indexCurve>
<logData><mnemonicList>T,X</mnemonicList><unitList>ms,m</unitList>
<data>0,1</data><data>100,2</data><data>200,3</data>
</logData></log>
</logs>)";
  const std::vector<Dataset> logs = ParseWitsmlLogs(xml, "t.xml");
  REQUIRE(logs.size() == 2);

  const Dataset& t = logs[0];
  CHECK(t.index_kind == IndexKind::kTime);
  CHECK(t.index_unit == "s");
  CHECK_THAT(t.source, Contains("t = 0 at 2016-01-31T23:59:59.250Z"));
  // 01:00:00.750+01:00 is 00:00:00.750Z, 0.5 s past midnight plus 0.75 s before it; 19:00:03.250-05:00
  // is 00:00:03.250Z. The stamps cross a month boundary.
  REQUIRE(t.rows() == 3);
  CHECK(t.index[0] == 0.0);
  CHECK(t.index[1] == Approx(1.5).margin(1e-9));
  CHECK(t.index[2] == Approx(4.0).margin(1e-9));
  CHECK(t.sample_time == 0.0);  // 1.5 s then 2.5 s: not uniform
  const Channel& hkld = t.Find("HKLD");
  CHECK(hkld.unit == "N");
  CHECK(hkld.values[0] == Approx(100.0 * 1000.0 * kLbf).epsilon(1e-12));
  CHECK(std::isnan(hkld.values[1]));  // the curve's own null value, -1
  CHECK(hkld.values[2] == Approx(200.0 * 1000.0 * kLbf).epsilon(1e-12));

  const Dataset& e = logs[1];
  CHECK(e.index_kind == IndexKind::kTime);
  CHECK(e.index_name == "T");
  CHECK(e.index[2] == Approx(0.2).epsilon(1e-15));
  CHECK(e.sample_time == Approx(0.1).epsilon(1e-12));
}

TEST_CASE("WITSML leap day and day boundary in date-time indices", "[io][witsml]") {
  const std::string xml = R"(<logs><log><indexType>date time</indexType><indexCurve>T</indexCurve>
<logData><mnemonicList>T,X</mnemonicList><unitList>,m</unitList>
<data>2016-02-28T23:59:59Z,1</data><data>2016-03-01T00:00:00Z,2</data>
</logData></log></logs>)";
  const Dataset log = ParseWitsmlLogs(xml, "leap.xml").at(0);
  // 2016 is a leap year: 29 February lies in between, so 1 s + 86400 s.
  CHECK(log.index[1] == 86401.0);
  CHECK(log.name == "log 1");  // no names in the file
}

TEST_CASE("WITSML log recorded upwards is reversed, namespace prefixes are accepted",
          "[io][witsml]") {
  const std::string xml = R"(<w:logs xmlns:w="http://www.witsml.org/schemas/1series">
<w:log><w:name>Up</w:name><w:indexType>measured depth</w:indexType><w:direction>decreasing</w:direction>
<w:indexCurve>D</w:indexCurve>
<w:logData><w:mnemonicList>D,X</w:mnemonicList><w:unitList>ft,m</w:unitList>
<w:data>1010,1</w:data><w:data>1005,2</w:data><w:data>1000,3</w:data>
</w:logData></w:log></w:logs>)";
  const Dataset log = ParseWitsmlLogs(xml, "up.xml").at(0);
  CHECK(log.name == "Up");
  REQUIRE(log.rows() == 3);
  CHECK(log.index[0] == Approx(1000.0 * 0.3048).epsilon(1e-15));
  CHECK(log.index[2] == Approx(1010.0 * 0.3048).epsilon(1e-15));
  CHECK(log.Find("X").values == std::vector<double>{3.0, 2.0, 1.0});

  const std::string bad = Replace(xml, "<w:data>1000,3</w:data>", "<w:data>1005,3</w:data>");
  CHECK_THAT(ParseError(bad), Contains("fixture.xml:5:55:") && Contains("does not decrease"));
}

TEST_CASE("WITSML unknown units: an error naming the curve, or kept unconverted", "[io][witsml]") {
  std::string xml = Replace(kDepthLog, "<unit>c/s</unit>", "<unit>furlong</unit>");
  xml = Replace(xml, "m,kN,c/s,unitless", "m,kN,furlong,unitless");
  // <unitList> text starts at column 11 of line 16; "m,kN," is 5 bytes.
  CHECK_THAT(ParseError(xml), Contains("fixture.xml:16:16:") && Contains("'RPM'") &&
                                  Contains("'furlong'") && Contains("skip_unknown_units"));

  const Dataset log = ParseWitsmlLogs(xml, "fixture.xml", {.skip_unknown_units = true}).at(0);
  const Channel& rpm = log.Find("RPM");
  CHECK(rpm.unit.empty());
  CHECK(rpm.source_unit == "furlong");
  CHECK(rpm.values == std::vector<double>{2.0, 0.5, 1.5});
  CHECK(log.Find("WOB").unit == "N");  // known units are still converted
}

TEST_CASE("WITSML units map: a curve's unit replaced or given, the index is a column by its name",
          "[io][witsml]") {
  std::string xml = Replace(kDepthLog, "<unit>c/s</unit>", "<unit>Euc</unit>");
  xml = Replace(xml, "m,kN,c/s,unitless", "m,kN,Euc,unitless");
  // Given a unit, the curve is converted from it (RPM is in c/s, whatever the file says).
  const Dataset log = ParseWitsmlLogs(xml, "fixture.xml", {.units = {{"RPM", "c/s"}}}).at(0);
  CHECK(log.Find("RPM").unit == "rad/s");
  CHECK(log.Find("RPM").values[0] == Approx(2.0 * kTwoPi).epsilon(1e-15));
  // A known unit can be replaced too, here WOB's kN by klb.
  const Dataset klb = ParseWitsmlLogs(kDepthLog, "fixture.xml", {.units = {{"WOB", "klb"}}}).at(0);
  CHECK(klb.Find("WOB").values[0] == Approx(12.5e3 * kLbf).epsilon(1e-12));
  // A key that no log has is an error naming it.
  CHECK_THAT(ParseError(kDepthLog, {.units = {{"ROP", "m/h"}}}), Contains("fixture.xml") && Contains("'ROP'"));
  // The index curve by its mnemonic, in metres, with the file's unit.
  const Dataset plain = ParseWitsmlLogs(kDepthLog, "fixture.xml").at(0);
  CHECK(plain.index_source_unit == "m");
  const Channel depth = plain.Column("DEPTH");
  CHECK(depth.unit == "m");
  CHECK(depth.values == std::vector<double>{1000.0, 1000.5, 1001.25});
  CHECK_THROWS_WITH(plain.Find("DEPTH"), Contains("'DEPTH' is the index"));
}

TEST_CASE("WITSML malformed documents: InputError with line:column and what was expected",
          "[io][witsml]") {
  SECTION("not XML") {
    CHECK_THAT(ParseError("this is not XML"), Contains("fixture.xml:1:16:") &&
                                                   Contains("no XML element") &&
                                                   Contains("expected a WITSML"));
    CHECK_THAT(ParseError(""), Contains("fixture.xml:1:1:"));
  }
  SECTION("truncated") {
    const std::string doc = kDepthLog;
    const std::string cut = doc.substr(0, doc.find("<data>1001.25"));
    CHECK_THAT(ParseError(cut), Contains("fixture.xml:18:") && Contains("truncated"));
  }
  SECTION("not a log export") {
    CHECK_THAT(ParseError("<?xml version=\"1.0\"?>\n<well/>"),
               Contains("fixture.xml:2:1:") && Contains("expected <logs>"));
  }
  SECTION("no <log>") {
    CHECK_THAT(ParseError("<?xml version=\"1.0\"?>\n  <logs version=\"1.4.1.1\"></logs>"),
               Contains("fixture.xml:2:3:") && Contains("no <log>"));
  }
  SECTION("a row with the wrong number of fields") {
    const std::string xml = Replace(kDepthLog, "<data>1000.5,-999.25,0.5,2016-01-03T10:00:01.000Z",
                                    "<data>1000.5,-999.25,0.5");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:18:7:") &&
                                    Contains("row 2 has 3 fields; expected 4"));
  }
  SECTION("a non-numeric value in a numeric curve") {
    const std::string xml = Replace(kDepthLog, "<data>1001.25,,", "<data>1001.25,abc,");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:19:15:") && Contains("'abc'") &&
                                    Contains("'WOB'") && Contains("expected a number"));
    // Windows line endings: the same line and column.
    std::string crlf;
    for (char c : xml) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    CHECK_THAT(ParseError(crlf), Contains("fixture.xml:19:15:"));
  }
  SECTION("an empty curve list") {
    const std::string xml = R"(<logs><log><name>L</name>
<logData>
<mnemonicList></mnemonicList>
</logData></log></logs>)";
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:3:1:") && Contains("curve list") &&
                                    Contains("empty"));
    CHECK_THAT(ParseError("<logs>\n<log><name>L</name></log></logs>"),
               Contains("fixture.xml:2:1:") && Contains("curve list is empty"));
  }
  SECTION("a duplicate index") {
    const std::string xml = Replace(kDepthLog, "<data>1000.5,", "<data>1000,");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:18:7:") && Contains("does not increase") &&
                                    Contains("strictly increasing"));
  }
  SECTION("a decreasing index") {
    const std::string xml = Replace(kDepthLog, "<data>1001.25,", "<data>999,");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:19:7:") && Contains("'999'") &&
                                    Contains("'1000.5'"));
  }
  SECTION("an index curve that is not in the curve list") {
    const std::string xml = Replace(kDepthLog, "<indexCurve>DEPTH", "<indexCurve>MD");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:8:1:") && Contains("'MD'"));
  }
  SECTION("<unitList> disagreeing with <logCurveInfo>") {
    const std::string xml = Replace(kDepthLog, "m,kN,c/s", "m,klb,c/s");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:16:13:") && Contains("'klb'") &&
                                    Contains("'kN'"));
  }
  SECTION("a depth index in a unit of time") {
    const std::string xml = Replace(Replace(kDepthLog, "<unitList>m,", "<unitList>s,"),
                                    "<mnemonic>DEPTH</mnemonic><unit>m</unit>",
                                    "<mnemonic>DEPTH</mnemonic><unit>s</unit>");
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:16:11:") && Contains("unit of length"));
  }
  SECTION("a bad time stamp") {
    const std::string xml = R"(<logs><log><indexType>date time</indexType>
<logData><mnemonicList>T,X</mnemonicList>
<data>2016-01-03T10:00:00Z,1</data>
<data>2016-02-30T10:00:00Z,1</data>
</logData></log></logs>)";
    CHECK_THAT(ParseError(xml), Contains("fixture.xml:4:7:") && Contains("ISO 8601"));
  }
}

TEST_CASE("WITSML file that does not exist", "[io][witsml]") {
  CHECK_THROWS_WITH(ReadWitsmlLogs("/nonexistent/log.xml"),
                    Contains("/nonexistent/log.xml") && Contains("no such file"));
}

// ---- The Volve exports (Equinor, well 15/9-F-4), when the shared data folder is present. ----

const std::filesystem::path kVolve = DERRICK_SOURCE_DIR "/../shared/data/volve_witsml";

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The text between the first `open` after `from` and the next '<'.
std::string ElementText(const std::string& xml, const std::string& open, size_t from = 0) {
  const size_t start = xml.find(open, from);
  REQUIRE(start != std::string::npos);
  return xml.substr(start + open.size(), xml.find('<', start + open.size()) - start - open.size());
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string field; std::getline(in, field, ',');) out.push_back(field);
  return out;
}

// Field `mnemonic` of the n-th (0-based) <data> row, read from the raw text, independently of the
// reader.
double RawValue(const std::string& xml, const std::string& mnemonic, int row) {
  const std::vector<std::string> names = SplitCommas(ElementText(xml, "<mnemonicList>"));
  const auto column = std::find(names.begin(), names.end(), mnemonic) - names.begin();
  REQUIRE(column < static_cast<long>(names.size()));
  size_t at = 0;
  for (int i = 0; i <= row; ++i) at = xml.find("<data>", at) + 1;
  return std::stod(SplitCommas(ElementText(xml, "<data>", at - 1)).at(column));
}

TEST_CASE("WITSML Volve ReamData depth log", "[io][witsml][data]") {
  const std::filesystem::path path = kVolve / "F-4_ReamData_depth_log_2_1_1_00001.xml";
  if (!std::filesystem::exists(path)) {
    DERRICK_SKIP(path << " is missing (the shared data folder is not installed)");
  }
  const std::string raw = ReadText(path);
  // By default an unknown unit is an error; TOTGAS_AVG's 'Euc' (an "engineering unit count" of the
  // gas detector, no physical unit) is the first one in <unitList> order. The file is one line, so
  // the column is the byte offset + 1.
  const size_t list = raw.find("<unitList>");
  const size_t euc = raw.find(",Euc,", list) + 1;
  CHECK_THROWS_WITH(ReadWitsmlLogs(path), Contains(":1:" + std::to_string(euc + 1) + ":") &&
                                              Contains("'TOTGAS_AVG'") && Contains("'Euc'"));

  const std::vector<Dataset> logs = ReadWitsmlLogs(path, {.skip_unknown_units = true});
  REQUIRE(logs.size() == 1);
  const Dataset& log = logs[0];
  CHECK(log.name == "NO 15/9-F-4/NO 15/9-F-4/ReamData");
  CHECK(log.index_kind == IndexKind::kDepth);
  CHECK(log.index_name == "Depth");
  CHECK(log.rows() == 5);
  // 42 curves: Depth is the index and Time (typeLogData "date time") is skipped, leaving 40.
  CHECK(log.channels.size() == 40);
  CHECK_THAT(log.source, Contains("skipped non-numeric curves: Time"));
  CHECK(log.index.front() == 2292.0);
  CHECK(log.index.back() == 2373.0);
  CHECK(log.Find("TOTGAS_AVG").unit.empty());
  CHECK(log.Find("TOTGAS_AVG").source_unit == "Euc");
  CHECK(log.Find("TOTGAS_AVG").unit_unknown());
  // The three curves in 'Euc' are the only ones kept unconverted; every other unit is known.
  int unknown = 0;
  for (const Channel& c : log.channels) unknown += c.unit_unknown();
  CHECK(unknown == 3);
  CHECK(log.Column("Depth").values == log.index);  // the depth index by its mnemonic
  CHECK(log.Column("Depth").unit == "m");
  CHECK(log.Find("MROUT").unit == "ohm.m");  // mud resistivity, a known unit
  // c/s -> rad/s, and N stays N; the reference is the raw text times 2*pi.
  CHECK(log.Find("BIT_RPM_MAX").values[0] ==
        Approx(RawValue(raw, "BIT_RPM_MAX", 0) * kTwoPi).epsilon(1e-15));
  CHECK(log.Find("HKLD_MAX").values[4] == RawValue(raw, "HKLD_MAX", 4));
}

TEST_CASE("WITSML Volve GenTime time log", "[io][witsml][data]") {
  const std::filesystem::path path = kVolve / "F-4_GenTime_time_log_1_6_1_00022.xml";
  if (!std::filesystem::exists(path)) {
    DERRICK_SKIP(path << " is missing (the shared data folder is not installed)");
  }
  const std::string raw = ReadText(path);
  const std::vector<Dataset> logs = ReadWitsmlLogs(path, {.skip_unknown_units = true});
  REQUIRE(logs.size() == 1);
  const Dataset& log = logs[0];
  CHECK(log.index_kind == IndexKind::kTime);
  CHECK(log.index_name == "Time");
  CHECK(log.rows() == 3605);
  CHECK(log.channels.size() == 78);  // 79 curves, one of which is the index
  CHECK_THAT(log.source, Contains("t = 0 at 2016-10-07T05:23:24.000Z"));
  // 05:23:24 to 08:11:35 is 2 h 48 min 11 s.
  CHECK(log.index.back() == 2 * 3600 + 48 * 60 + 11);
  CHECK(log.index[1] == 3.0);  // 05:23:27
  CHECK(log.Find("HKLD_AVG").values[1000] == RawValue(raw, "HKLD_AVG", 1000));
  CHECK(log.Find("SURF_RPM").values[3604] ==
        Approx(RawValue(raw, "SURF_RPM", 3604) * kTwoPi).epsilon(1e-15));
}

}  // namespace
}  // namespace derrick::io
