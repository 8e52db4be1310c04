#include "support/csv_writer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "support/number_format.h"
#include "temp_dir.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

TEST_CASE("WriteCsv: header gives units and the values parse back to 10 significant digits", "[app]") {
  testing::TempDir tmp;
  const std::vector<double> time = {0.0, 1e-5, 2e-5, 0.125, 1234.5};
  const std::vector<double> speed = {0.0, 1.0 / 3.0, -2.718281828459045, 6.02214076e23, -1e-300};
  const fs::path file = tmp.path() / "response.csv";
  WriteCsv(file, {{"time", "s", time}, {"bit_speed", "rad/s", speed}});

  const std::vector<std::string> lines = SplitLines(testing::ReadFile(file));
  REQUIRE(lines.size() == 1 + time.size());
  CHECK(lines[0] == "time [s],bit_speed [rad/s]");
  for (std::size_t r = 0; r < time.size(); ++r) {
    const std::vector<std::string> cells = SplitCells(lines[r + 1]);
    REQUIRE(cells.size() == 2);
    // %.10g rounds to 10 significant digits: relative error ≤ 5e-10.
    CHECK(std::strtod(cells[0].c_str(), nullptr) == Approx(time[r]).epsilon(5e-10).margin(0));
    CHECK(std::strtod(cells[1].c_str(), nullptr) == Approx(speed[r]).epsilon(5e-10).margin(0));
  }
  CHECK(lines[2] == "1e-05,0.3333333333");
  CHECK(testing::Entries(tmp.path()) == std::vector<std::string>{"response.csv"});
}

TEST_CASE("FormatNumber matches printf %.10g and spells non-finite values portably", "[app]") {
  for (double v : {0.0, -0.0, 1.0, -1.5, 0.1, 1.0 / 3.0, 1e-5, 123456789012.0, 1e21, 9.999999999e-7,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::denorm_min()}) {
    char expected[64];
    std::snprintf(expected, sizeof(expected), "%.10g", v);  // Independent reference: the C library.
    CHECK(FormatNumber(v) == expected);
  }
  CHECK(FormatNumber(std::nan("")) == "nan");
  CHECK(FormatNumber(-std::nan("")) == "nan");
  CHECK(FormatNumber(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(FormatNumber(-std::numeric_limits<double>::infinity()) == "-inf");
  CHECK(FormatNumber(2.0 / 3.0, 3) == "0.667");
}

TEST_CASE("WriteCsv: non-finite values, empty units, quoting and zero rows", "[app]") {
  std::ostringstream out;
  WriteCsv(out, {{"t", "s", {0.0, 1.0}},
                 {"ratio", "", {std::nan(""), std::numeric_limits<double>::infinity()}},
                 {"a,b", "N\"m", {1.0, -std::numeric_limits<double>::infinity()}}});
  CHECK(out.str() == "t [s],ratio,\"a,b [N\"\"m]\"\n0,nan,1\n1,inf,-inf\n");

  std::ostringstream empty;
  WriteCsv(empty, {{"t", "s", {}}});
  CHECK(empty.str() == "t [s]\n");
}

TEST_CASE("WriteCsv: columns of different lengths are rejected and nothing is written", "[app]") {
  testing::TempDir tmp;
  const fs::path file = tmp.path() / "bad.csv";
  CHECK_THROWS_AS(WriteCsv(file, {{"t", "s", {0.0, 1.0}}, {"x", "m", {0.0}}}), std::invalid_argument);
  CHECK_THROWS_AS(WriteCsv(file, {}), std::invalid_argument);
  CHECK_THROWS_AS(WriteCsv(file, {{"", "s", {0.0}}}), std::invalid_argument);
  CHECK(testing::Entries(tmp.path()).empty());
}

TEST_CASE("WriteCsv: a long log is written row by row in order", "[app]") {
  testing::TempDir tmp;
  const std::size_t n = 200000;  // Several 64 KiB write blocks.
  std::vector<double> t(n), x(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = static_cast<double>(i) * 1e-3;
    x[i] = std::sin(static_cast<double>(i));
  }
  const fs::path file = tmp.path() / "long.csv";
  WriteCsv(file, {{"time", "s", t}, {"x", "m", x}});
  const std::vector<std::string> lines = SplitLines(testing::ReadFile(file));
  REQUIRE(lines.size() == n + 1);
  CHECK(lines[n] == FormatNumber(t[n - 1]) + "," + FormatNumber(x[n - 1]));
  CHECK(lines[n / 2 + 1] == FormatNumber(t[n / 2]) + "," + FormatNumber(x[n / 2]));
}

}  // namespace
}  // namespace derrick::app
