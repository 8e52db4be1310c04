#include "derrick/io/csv_dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "support/unit_constants.h"

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "skip.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

using testing::kFt;
using testing::kKlb;
using testing::kRel;
using testing::kRpm;

std::string SharedData() { return DERRICK_SOURCE_DIR "/../shared/data"; }

TEST_CASE("CSV header units in [], (), () without space and none, converted to SI", "[io][csv]") {
  const std::string text =
      "\"Depth (ft)\",WOB [klb],RPM(rpm),Note\n"
      "100,25,120,1\n"
      "101,,60,2\n"
      "102,-999.25,90,NaN\n";
  CsvOptions options;
  options.index_column = "Depth";
  const Dataset d = ParseCsvDataset(text, "fixture.csv", options);

  CHECK(d.source == "fixture.csv");
  CHECK(d.name == "fixture");
  CHECK(d.index_kind == IndexKind::kDepth);  // auto, from "ft"
  CHECK(d.index_name == "Depth");
  CHECK(d.index_unit == "m");
  REQUIRE(d.rows() == 3);
  CHECK(d.index[0] == Approx(100 * kFt).epsilon(kRel));
  CHECK(d.index[2] == Approx(102 * kFt).epsilon(kRel));
  CHECK(d.sample_time == 0.0);

  REQUIRE(d.channels.size() == 3);  // the index column is not a channel
  const Channel& wob = d.Find("WOB");
  CHECK(wob.unit == "N");
  CHECK(wob.source_unit == "klb");
  CHECK(wob.values[0] == Approx(25 * kKlb).epsilon(kRel));
  CHECK(std::isnan(wob.values[1]));  // empty cell
  CHECK(std::isnan(wob.values[2]));  // -999.25
  const Channel& rpm = d.Find("RPM");
  CHECK(rpm.unit == "rad/s");
  CHECK(rpm.values[0] == Approx(120 * kRpm).epsilon(kRel));
  const Channel& note = d.Find("Note");
  CHECK(note.unit.empty());
  CHECK(note.source_unit.empty());
  CHECK(note.values[1] == 2.0);
  CHECK(std::isnan(note.values[2]));  // "NaN"
}

TEST_CASE("CSV without an index column: rows are samples with the given sample time", "[io][csv]") {
  CsvOptions options;
  options.sample_time = 4.0;
  const Dataset d = ParseCsvDataset("u,y\n1,2\n3,4\n5,6\n", "s", options);
  CHECK(d.index_kind == IndexKind::kSample);
  CHECK(d.index == std::vector<double>{0, 1, 2});
  CHECK(d.sample_time == 4.0);
  CHECK(d.channels.size() == 2);
  CHECK(d.Find("y").values == std::vector<double>{2, 4, 6});
}

TEST_CASE("CSV time index: kind from the unit, sample time found from uniform rows", "[io][csv]") {
  CsvOptions options;
  options.index_column = "t";
  const Dataset d = ParseCsvDataset("t (ms),x\n0,1\n10,2\n20,3\n", "t", options);
  CHECK(d.index_kind == IndexKind::kTime);
  CHECK(d.index_unit == "s");
  CHECK(d.index[2] == Approx(0.020).epsilon(kRel));
  CHECK(d.sample_time == Approx(0.010).epsilon(1e-12));

  const Dataset uneven = ParseCsvDataset("t (s),x\n0,1\n1,2\n3,3\n", "t", options);
  CHECK(uneven.sample_time == 0.0);

  options.index_column = "";
  options.index_kind = "time";
  options.sample_time = 0.5;
  const Dataset implicit = ParseCsvDataset("x\n1\n2\n3\n", "t", options);
  CHECK(implicit.index_kind == IndexKind::kTime);
  CHECK(implicit.index == std::vector<double>{0.0, 0.5, 1.0});
}

TEST_CASE("CSV delimiters", "[io][csv]") {
  SECTION("semicolon") {
    const Dataset d = ParseCsvDataset("a;b (psi)\n1;2\n3;4\n", "x");
    CHECK(d.Find("b").values[1] == Approx(4 * 6894.757293168).epsilon(kRel));
  }
  SECTION("tab") {
    const Dataset d = ParseCsvDataset("a\tb\n1\t2\n", "x");
    CHECK(d.Find("b").values[0] == 2.0);
  }
  SECTION("runs of spaces") {
    const Dataset d = ParseCsvDataset("  a   b    c\n  1   2    3\n 4 5   6\n", "x");
    REQUIRE(d.channels.size() == 3);
    CHECK(d.Find("c").values == std::vector<double>{3, 6});
  }
  SECTION("single column, comma header with spaces") {
    const Dataset d = ParseCsvDataset("Hook load (klb)\n1\n2\n", "x");
    REQUIRE(d.channels.size() == 1);
    CHECK(d.channels[0].name == "Hook load");
  }
  SECTION("given explicitly") {
    CsvOptions options;
    options.delimiter = ';';
    const Dataset d = ParseCsvDataset("a,b;c\n1;2\n", "x", options);
    CHECK(d.channels[0].name == "a,b");
  }
  SECTION("unsupported") {
    CsvOptions options;
    options.delimiter = '|';
    CHECK_THROWS_WITH(ParseCsvDataset("a|b\n1|2\n", "x", options), Contains("delimiter"));
  }
}

TEST_CASE("CSV quoting, CRLF line ends, blank lines and a leading plus", "[io][csv]") {
  const Dataset d = ParseCsvDataset("\"a, quoted\",\"b \"\"x\"\"\"\r\n\r\n\"+1.5\",-2e3\r\n   \r\n3,4\r\n", "x");
  REQUIRE(d.rows() == 2);
  CHECK(d.channels[0].name == "a, quoted");
  CHECK(d.channels[1].name == "b \"x\"");
  CHECK(d.channels[0].values[0] == 1.5);
  CHECK(d.channels[1].values[0] == -2000.0);
}

TEST_CASE("CSV with a UTF-8 byte order mark", "[io][csv]") {
  const Dataset d = ParseCsvDataset("\xEF\xBB\xBF" "a,b\n1,2\n", "x");
  CHECK(d.channels[0].name == "a");
}

TEST_CASE("CSV columns logged twice in two units get the unit in their name", "[io][csv]") {
  const Dataset d = ParseCsvDataset("Depth(ft),Depth(m),WOB (klb),WOB (kN)\n100,30.48,1,4.448\n", "x");
  REQUIRE(d.channels.size() == 4);
  CHECK(d.channels[0].name == "Depth");
  CHECK(d.channels[1].name == "Depth [m]");
  CHECK(d.channels[2].name == "WOB");
  CHECK(d.channels[3].name == "WOB [kN]");
  // Both columns measure the same depth: equal in SI to the file's rounding.
  CHECK(d.channels[0].values[0] == Approx(d.channels[1].values[0]).epsilon(kRel));
  CHECK_THROWS_WITH(ParseCsvDataset("a,a\n1,2\n", "x"), Contains("columns 1 and 2"));
  // The same name in the same unit twice is two claims to one quantity: refused, not renamed.
  CHECK_THROWS_WITH(ParseCsvDataset("t [s],y [m/s],y [m/s]\n0,1,2\n", "x"), Contains("columns 2 and 3 are both 'y [m/s]'"));
}

TEST_CASE("CSV column_units overrides a header's unit, to_si = false keeps the file's values", "[io][csv]") {
  CsvOptions options;
  options.column_units = {{"ROP(1 ft)", "ft/h"}};
  const Dataset d = ParseCsvDataset("ROP(1 ft),x\n36,1\n", "x", options);
  CHECK(d.Find("ROP").unit == "m/s");
  CHECK(d.Find("ROP").values[0] == Approx(36 * kFt / 3600).epsilon(kRel));

  options.column_units = {{"nope", "m"}};
  CHECK_THROWS_WITH(ParseCsvDataset("a,b\n1,2\n", "x", options), Contains("'nope'"));

  CsvOptions raw;
  raw.to_si = false;
  const Dataset r = ParseCsvDataset("ROP(1 ft),w (klb)\n36,25\n", "x", raw);
  CHECK(r.Find("w").values[0] == 25.0);
  CHECK(r.Find("w").unit == "klb");
  CHECK(r.Find("ROP").unit == "1 ft");
}

TEST_CASE("CSV field-export headers: a space inside the brackets, quoted cells, units read, never guessed",
          "[io][csv]") {
  // The forms of the Utah FORGE 58-32 export ("Depth(ft)", "weight on bit (k-lbs)", "Temp Out( degF)",
  // "Flow Out %"), written here so that the test runs without ../shared/data.
  const std::string text =
      "Depth(ft),\"weight on bit (k-lbs)\",Temp Out( degF),Rotary Speed [ rpm ],Flow Out %,WOB\n"
      "100,25,212,120,50,7\n"
      "101,30,32,60,51,8\n";
  CsvOptions options;
  options.index_column = "Depth";
  const Dataset d = ParseCsvDataset(text, "forge_like.csv", options);
  CHECK(d.index_source_unit == "ft");
  CHECK(d.index[1] == Approx(101 * kFt).epsilon(kRel));
  CHECK(d.Find("weight on bit").unit == "N");
  CHECK(d.Find("weight on bit").source_unit == "k-lbs");
  CHECK(d.Find("weight on bit").values[1] == Approx(30 * kKlb).epsilon(kRel));
  CHECK(d.Find("Temp Out").unit == "K");
  CHECK(d.Find("Temp Out").values[0] == Approx(373.15).epsilon(kRel));  // 212 degF boils water
  CHECK(d.Find("Temp Out").values[1] == Approx(273.15).epsilon(kRel));  // 32 degF freezes it
  CHECK(d.Find("Rotary Speed").values[0] == Approx(120 * kRpm).epsilon(kRel));
  // No brackets, no unit: neither "%" at the end of a name nor a bare "WOB" is taken as a unit.
  CHECK(d.Find("Flow Out %").unit.empty());
  CHECK(d.Find("Flow Out %").values[0] == 50.0);
  CHECK(d.Find("WOB").unit.empty());
  CHECK(d.Find("WOB").values[0] == 7.0);
  // The index is a column by its name too, with its unit (Dataset::Column), but not a channel.
  const Channel depth = d.Column("Depth");
  CHECK(depth.unit == "m");
  CHECK(depth.source_unit == "ft");
  CHECK(depth.values == d.index);
  CHECK_THROWS_WITH(d.Find("Depth"), Contains("forge_like.csv") && Contains("'Depth' is the index"));
  CHECK_THROWS_WITH(d.Column("Depht"), Contains("no channel 'Depht'") && Contains("index: Depth"));
}

TEST_CASE("CSV skip_unknown_units keeps a column whose unit is unknown unconverted, never the index",
          "[io][csv]") {
  const std::string text = "Depth (ft),ROP(1 ft),Total Gas (Euc),WOB (klb)\n100,36,0.5,25\n101,40,0.7,30\n";
  CsvOptions options;
  options.index_column = "Depth";
  // By default the whole file is refused, naming the first such column.
  CHECK_THROWS_WITH(ParseCsvDataset(text, "g.csv", options),
                    Contains("g.csv:1:") && Contains("column 2 'ROP'") && Contains("'1 ft'") &&
                        Contains("units = {\"ROP\""));
  options.skip_unknown_units = true;
  const Dataset d = ParseCsvDataset(text, "g.csv", options);
  const Channel& gas = d.Find("Total Gas");
  CHECK(gas.unit_unknown());
  CHECK(gas.unit.empty());
  CHECK(gas.source_unit == "Euc");
  CHECK(gas.values == std::vector<double>{0.5, 0.7});  // as written
  CHECK(d.Find("ROP").unit_unknown());
  CHECK_FALSE(d.Find("WOB").unit_unknown());
  CHECK(d.Find("WOB").values[0] == Approx(25 * kKlb).epsilon(kRel));
  // The units map still gives such a column its unit, and then it is converted.
  options.column_units = {{"ROP(1 ft)", "ft/h"}};
  const Dataset given = ParseCsvDataset(text, "g.csv", options);
  CHECK_FALSE(given.Find("ROP").unit_unknown());
  CHECK(given.Find("ROP").values[0] == Approx(36 * kFt / 3600).epsilon(kRel));
  // The index must always be in a known unit: the rows are placed by it.
  CsvOptions index;
  index.index_column = "Depth";
  index.skip_unknown_units = true;
  CHECK_THROWS_WITH(ParseCsvDataset("Depth (furlong),x\n1,2\n", "i.csv", index),
                    Contains("i.csv:1:") && Contains("the index column 1 'Depth'") && Contains("'furlong'"));
}

TEST_CASE("CSV trailing delimiter: an unnamed empty column is dropped", "[io][csv]") {
  const Dataset d = ParseCsvDataset("\"a\",\"b\",\n1,2,\n3,,\n", "x");
  REQUIRE(d.channels.size() == 2);
  CHECK(std::isnan(d.Find("b").values[1]));
  CHECK_THROWS_WITH(ParseCsvDataset("a,b,\n1,2,\n3,4,5\n", "x"),
                    Contains("x:3:") && Contains("column 3 has no name"));
}

TEST_CASE("CSV errors name the line, the column and what was expected", "[io][csv]") {
  CsvOptions depth;
  depth.index_column = "Depth";
  SECTION("empty file") {
    CHECK_THROWS_WITH(ParseCsvDataset("", "e.csv"), Contains("e.csv") && Contains("empty"));
    CHECK_THROWS_WITH(ParseCsvDataset("\n  \n", "e.csv"), Contains("empty"));
  }
  SECTION("no data rows") {
    CHECK_THROWS_WITH(ParseCsvDataset("a,b\n\n", "h.csv"), Contains("h.csv:1:") && Contains("no data rows"));
  }
  SECTION("wrong cell count") {
    CHECK_THROWS_WITH(ParseCsvDataset("a,b,c\n1,2,3\n4,5\n", "w.csv"),
                      Contains("w.csv:3:") && Contains("expected 3 cells") && Contains("found 2"));
  }
  SECTION("non-numeric cell") {
    CHECK_THROWS_WITH(ParseCsvDataset("Depth (ft),WOB (klb)\n1,2\n2,abc\n", "n.csv", depth),
                      Contains("n.csv:3:") && Contains("column 2 'WOB'") && Contains("'abc'"));
    CHECK_THROWS_WITH(ParseCsvDataset("a\n1\ninf\n", "n.csv"), Contains("n.csv:3:") && Contains("finite"));
    CHECK_THROWS_WITH(ParseCsvDataset("a\n1\n1e999\n", "n.csv"), Contains("n.csv:3:"));
    CHECK_THROWS_WITH(ParseCsvDataset("a (klb)\n1\n1e306\n", "n.csv"),
                      Contains("n.csv:3:") && Contains("out of range"));
  }
  SECTION("duplicate index") {
    CHECK_THROWS_WITH(ParseCsvDataset("Depth (ft),x\n1,0\n2,0\n2,0\n", "d.csv", depth),
                      Contains("d.csv:4:") && Contains("row 3") && Contains("duplicate or decreasing"));
  }
  SECTION("decreasing index") {
    CHECK_THROWS_WITH(ParseCsvDataset("Depth (ft),x\n1,0\n3,0\n2,0\n", "d.csv", depth),
                      Contains("d.csv:4:") && Contains("row 3") && Contains("not greater"));
  }
  SECTION("null index") {
    CHECK_THROWS_WITH(ParseCsvDataset("Depth (ft),x\n1,0\n,0\n", "d.csv", depth),
                      Contains("d.csv:3:") && Contains("null"));
  }
  SECTION("unknown unit, at line 1, naming the column") {
    CHECK_THROWS_WITH(ParseCsvDataset("a,b (furlong)\n1,2\n", "u.csv"),
                      Contains("u.csv:1:") && Contains("column 2 'b'") && Contains("furlong"));
  }
  SECTION("unclosed quote") {
    CHECK_THROWS_WITH(ParseCsvDataset("a,b\n1,\"2\n", "q.csv"), Contains("q.csv:2:") && Contains("quote"));
  }
  SECTION("NUL byte") {
    const std::string text("a,b\n1,2\n3,\0\n", 12);
    CHECK_THROWS_WITH(ParseCsvDataset(text, "z.csv"), Contains("z.csv:3:") && Contains("NUL"));
  }
  SECTION("index kind that cannot be inferred, and options that make no sense") {
    CsvOptions o;
    o.index_column = "a";
    CHECK_THROWS_WITH(ParseCsvDataset("a (psi),b\n1,2\n", "k.csv", o), Contains("cannot tell the index kind") && Contains("expected a unit of time or length"));
    o.index_kind = "time";
    CHECK_THROWS_WITH(ParseCsvDataset("a (ft),b\n1,2\n", "k.csv", o), Contains("not a unit of time"));
    o.index_kind = "sideways";
    CHECK_THROWS_WITH(ParseCsvDataset("a,b\n1,2\n", "k.csv", o), Contains("sideways"));
    o.index_kind = "auto";
    o.index_column = "zz";
    CHECK_THROWS_WITH(ParseCsvDataset("a,b\n1,2\n", "k.csv", o), Contains("'zz'"));
    depth.sample_time = 1.0;
    CHECK_THROWS_WITH(ParseCsvDataset("Depth (ft),x\n1,0\n", "k.csv", depth), Contains("sample_time"));
  }
}

TEST_CASE("CSV with a wide header and a short first row is a cell-count error", "[io][csv]") {
  // Memory reserved for the rows must follow the data, not the header's width times the file size.
  std::string text;
  for (int j = 0; j < 20000; ++j) text += (j ? ",c" : "c") + std::to_string(j);
  text += "\n1\n";
  text += std::string(100000, '\n');
  CHECK_THROWS_WITH(ParseCsvDataset(text, "wide.csv"), Contains("wide.csv:2:") && Contains("expected 20000 cells"));
}

TEST_CASE("CSV columns: only the named columns are parsed, the others may hold text", "[io][csv]") {
  const std::string text =
      "time [s],WOB [klb],note,RPM (rpm)\n"
      "0,10,\"spud, first bit\",60\n"
      "1,20,ok,90\n";
  CsvOptions options;
  options.index_column = "time";
  options.columns = {"RPM (rpm)"};  // the whole header cell works as for index_column
  const Dataset d = ParseCsvDataset(text, "some.csv", options);
  REQUIRE(d.channels.size() == 1);  // the index is read although the list does not name it
  CHECK(d.channels[0].name == "RPM");
  CHECK(d.channels[0].values[1] == Approx(90 * kRpm).epsilon(kRel));
  CHECK(d.index[1] == 1.0);

  SECTION("a column not read may have an unknown unit or an empty header cell") {
    CsvOptions o;
    o.columns = {"x"};
    const Dataset only_x = ParseCsvDataset("x,ROP(1 ft),\n1,fast,3\n2,slow,\n", "odd.csv", o);
    REQUIRE(only_x.channels.size() == 1);
    CHECK(only_x.channels[0].values == std::vector<double>{1.0, 2.0});
  }
  SECTION("the rows still need a cell per header cell") {
    CsvOptions o = options;
    o.columns = {"x"};
    CHECK_THROWS_WITH(ParseCsvDataset("time [s],x,note\n0,1\n", "short.csv", o),
                      Contains("short.csv:2: ") && Contains("expected 3 cells"));
  }
  SECTION("a name the header does not have is an error listing the columns") {
    CsvOptions typo = options;
    typo.columns = {"RMP"};
    CHECK_THROWS_WITH(ParseCsvDataset(text, "some.csv", typo),
                      Contains("some.csv:1: ") && Contains("'RMP'") && Contains("'RPM'"));
  }
}

TEST_CASE("CSV comment lines are skipped anywhere when asked for, and only then", "[io][csv]") {
  const std::string text =
      "# exported by a rig logger\n"
      "  # columns: time, x\n"
      "t [s],x\n"
      "0,1\n"
      "#pause\n"
      "1,2\n";
  CsvOptions options;
  options.index_column = "t";
  options.comment = '#';
  const Dataset d = ParseCsvDataset(text, "notes.csv", options);
  CHECK(d.index == std::vector<double>{0.0, 1.0});
  CHECK(d.header_where == "notes.csv:3");
  // Without it a '#' line is the header.
  CHECK_THROWS_AS(ParseCsvDataset(text, "notes.csv", CsvOptions{}), InputError);
  // Only whole lines: a '#' in a cell is text.
  CHECK_THROWS_WITH(ParseCsvDataset("t [s],x\n0,#1\n", "cell.csv", options), Contains("'#1'"));
}

TEST_CASE("CSV without null values: an empty cell is an error that does not offer a null", "[io][csv]") {
  CsvOptions options;
  options.null_values = {};
  CHECK_THROWS_WITH(ParseCsvDataset("x,y\n1,\n", "strict.csv", options),
                    Contains("strict.csv:2: column 2 'y': expected a finite number, found ''"));
}

TEST_CASE("ReadCsvDataset reads a file and names it, a missing file is an InputError", "[io][csv]") {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / "derrick_csv_dataset_test.csv";
  {
    std::ofstream out(path);
    out << "t (s),x (ft)\n0,1\n1,2\n";
  }
  CsvOptions options;
  options.index_column = "t";
  const Dataset d = ReadCsvDataset(path, options);
  std::filesystem::remove(path);
  CHECK(d.name == "derrick_csv_dataset_test");
  CHECK(d.sample_time == 1.0);
  CHECK(d.Find("x").values[1] == Approx(2 * kFt).epsilon(kRel));
  CHECK_THROWS_WITH(ReadCsvDataset("/nonexistent/derrick.csv"), Contains("/nonexistent/derrick.csv"));
}

TEST_CASE("CSV real data: Utah FORGE 58-32 rig log", "[io][csv][shared_data]") {
  const std::filesystem::path path = SharedData() + "/utah_forge_58-32/Well_58-32.csv";
  if (!std::filesystem::exists(path)) {
    DERRICK_SKIP(path << " is absent (shared data folder missing)");
  }
  // "ROP(1 ft)" is ROP averaged over 1 ft, in ft/h (data README); "1 ft" is no unit.
  CsvOptions options;
  options.column_units = {{"ROP(1 ft)", "ft/h"}, {"ROP(1 m)", "m/h"}};
  const Dataset d = ReadCsvDataset(path, options);
  // 7312 lines: the header and 7311 rows (the data README says 7310; `wc -l` counts 7311 line
  // breaks because the last row has none, and awk counts 7312 records of 27 fields).
  CHECK(d.rows() == 7311);
  CHECK(d.channels.size() == 27);
  const Channel& depth = d.Find("Depth");
  CHECK(depth.unit == "m");
  CHECK(depth.values.front() == Approx(85.18 * kFt).epsilon(kRel));  // first row: 85.18 ft
  CHECK(depth.values.back() == Approx(7536.25 * kFt).epsilon(kRel));
  // Logged twice, in ft and in m rounded to 0.01 m: the two agree to the rounding.
  CHECK(std::abs(d.Find("Depth [m]").values.front() - depth.values.front()) < 0.005 + 1e-12);
  const Channel& wob = d.Find("weight on bit");
  CHECK(wob.unit == "N");
  CHECK(wob.source_unit == "k-lbs");
  CHECK(d.Find("ROP").values.front() == Approx(56.8 * kFt / 3600).epsilon(kRel));
  CHECK(d.Find("Temp Out").unit == "K");  // "Temp Out( degF)"
  CHECK(d.Find("Temp Out").values.front() == Approx((93.49 - 32) * 5 / 9 + 273.15).epsilon(kRel));
  CHECK(d.Find("Flow Out %").unit.empty());  // no bracket: not a unit

  // The depth is not strictly increasing: line 1005 repeats line 1004 (1131.2 ft), so it cannot be
  // the index as it stands.
  options.index_column = "Depth";
  CHECK_THROWS_WITH(ReadCsvDataset(path, options), Contains(":1005:") && Contains("row 1004"));
}

TEST_CASE("CSV real data: cascaded tanks benchmark", "[io][csv][shared_data]") {
  const std::filesystem::path path = SharedData() + "/cascaded_tanks/dataBenchmark.csv";
  if (!std::filesystem::exists(path)) {
    DERRICK_SKIP(path << " is absent (shared data folder missing)");
  }
  CsvOptions options;
  options.sample_time = 4.0;
  const Dataset d = ReadCsvDataset(path, options);
  CHECK(d.rows() == 1024);
  REQUIRE(d.channels.size() == 5);  // the trailing comma's empty column is dropped
  CHECK(d.channels[0].name == "uEst");
  CHECK(d.channels[4].name == "Ts");
  CHECK(d.Find("uEst").values[0] == 3.2567);
  CHECK(d.Find("yVal").values[1] == 4.9722);
  CHECK(d.Find("Ts").values[0] == 4.0);
  CHECK(std::isnan(d.Find("Ts").values[1]));  // given on the first row only
  CHECK(d.sample_time == 4.0);
}

TEST_CASE("a CSV without a header line reads with the header the caller gives") {
  // The DSATS surface data's layout: no header, the first line is data.
  CsvOptions o;
  o.header = {"time [s]", "block height [ft]", "hookload [klbf]"};
  o.index_column = "time";
  const Dataset d = ParseCsvDataset("0.97,44.34,34.8\n1.83,44.30,34.9\n2.54,44.20,35.2\n", "dsats.csv", o);
  REQUIRE(d.rows() == 3);
  CHECK(d.index[0] == Approx(0.97));
  CHECK(d.Find("block height").values[1] == Approx(44.30 * 0.3048));
  CHECK(d.Find("hookload").unit == "N");
  // A row with another cell count names its line: the file's first line is line 1.
  CHECK_THROWS_WITH(ParseCsvDataset("0.97,44.34,34.8\n1.83,44.30\n", "dsats.csv", o),
                    Contains("dsats.csv:2"));
}

}  // namespace
}  // namespace derrick::io
