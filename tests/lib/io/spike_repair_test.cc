#include "derrick/io/spike_repair.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"
#include "skip.h"

namespace derrick::io {
namespace {

double Sum(const std::vector<double>& x) { return std::accumulate(x.begin(), x.end(), 0.0); }

// A positive encoder speed (rad/s) with a smooth dip below zero, as the UFRJ rig's top speed has:
// 15 samples down to −17 rad/s over a base of 5 + sin.
std::vector<double> SpeedWithDip(int n, int at) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = 5.0 + std::sin(2 * std::numbers::pi * i / 230.0);
  for (int k = 0; k < 15; ++k) x[at + k] -= 22.0 * std::sin(std::numbers::pi * (k + 1) / 16.0);
  return x;
}

TEST_CASE("spike repair keeps the integral to 1e-9 and the fill inside the physical range") {
  std::vector<double> x = SpeedWithDip(2000, 700);
  const double before = Sum(x);
  SpikeRepairOptions o;
  o.below = 0.0;
  const SpikeRepairReport r = RepairSpikes(x, o);
  REQUIRE(r.segments.size() == 1);
  CHECK(r.flagged_samples > 0);
  CHECK(r.repaired_samples >= 15);
  CHECK(r.out_of_range == 0);
  CHECK(std::abs(Sum(x) - before) <= 1e-9 * std::abs(before));
  for (double v : x) CHECK(v >= 0.0);
  // Outside the segment nothing moved.
  const std::vector<double> raw = SpeedWithDip(2000, 700);
  for (int i = 0; i < r.segments[0].first; ++i) REQUIRE(x[i] == raw[i]);
  for (int i = r.segments[0].last + 1; i < 2000; ++i) REQUIRE(x[i] == raw[i]);
}

TEST_CASE("plain interpolation across the dip would lose its area, the repair keeps it") {
  // The twist of the rig's string is ∫(ω_top − ω_bit): what the README's caveat is about.
  std::vector<double> x = SpeedWithDip(2000, 700);
  const double before = Sum(x);
  SpikeRepairOptions o;
  o.below = 0.0;
  const SpikeRepairReport r = RepairSpikes(x, o);
  const SpikeSegment& s = r.segments[0];
  const std::vector<double> raw = SpeedWithDip(2000, 700);
  double interpolated = before;
  for (int i = s.first; i <= s.last; ++i) {
    const double line = raw[s.first - 1] + (raw[s.last + 1] - raw[s.first - 1]) * (i - s.first + 1) / (s.last - s.first + 2);
    interpolated += line - raw[i];
  }
  CHECK(std::abs(interpolated - before) > 100.0);  // about 15·22·2/π of area lost
  CHECK(std::abs(Sum(x) - before) <= 1e-9 * std::abs(before));
}

TEST_CASE("Hampel's identifier finds an isolated spike and the repair keeps its area") {
  std::vector<double> x(500);
  for (int i = 0; i < 500; ++i) x[i] = std::cos(i * 0.05);
  x[250] += 8.0;
  const double before = Sum(x);
  SpikeRepairOptions o;
  o.threshold = 5.0;
  o.window = 10;
  const SpikeRepairReport r = RepairSpikes(x, o);
  REQUIRE(r.segments.size() == 1);
  CHECK(r.segments[0].run_first == 250);
  CHECK(r.segments[0].run_last == 250);
  CHECK(r.segments[0].extreme == Approx(std::cos(250 * 0.05) + 8.0));
  CHECK(std::abs(Sum(x) - before) <= 1e-9 * std::abs(before));
}

TEST_CASE("a clean signal is left alone") {
  std::vector<double> x(300);
  for (int i = 0; i < 300; ++i) x[i] = 1.0 + 0.5 * std::sin(i * 0.1);
  const std::vector<double> raw = x;
  SpikeRepairOptions o;
  o.below = 0.0;
  o.threshold = 6.0;
  const SpikeRepairReport r = RepairSpikes(x, o);
  CHECK(r.flagged_samples == 0);
  CHECK(r.segments.empty());
  CHECK(x == raw);
}

TEST_CASE("spike repair rejects bad input") {
  std::vector<double> x = {1.0, NAN, 2.0};
  CHECK_THROWS_AS(RepairSpikes(x, {}), InputError);
  std::vector<double> y = {1.0, 2.0};
  SpikeRepairOptions o;
  o.below = 3.0;
  o.above = 1.0;
  CHECK_THROWS_AS(RepairSpikes(y, o), InputError);
  o = {};
  o.threshold = -1;
  CHECK_THROWS_AS(RepairSpikes(y, o), InputError);
}

TEST_CASE("the UFRJ rig's top speed: every glitch repaired, the angle kept") {
  const std::filesystem::path file = DERRICK_SOURCE_DIR "/../shared/data/ufrj_stick_slip_rig/Training.csv";
  if (!std::filesystem::exists(file)) {
    DERRICK_SKIP("../shared/data is absent");
  }
  CsvOptions csv;
  csv.column_units = {{"Time", "s"}, {"Output Speed", "rpm"}, {"Input Torque", "N.m"}, {"Input Speed", "rpm"},
                      {"Weight on bit", "N"}};
  Dataset d = ReadCsvDataset(file, csv);
  const double before = Sum(d.Find("Input Speed").values);
  SpikeRepairOptions o;
  o.below = 0.0;
  const SpikeRepairReport r = RepairSpikes(d, "Input Speed", o);
  // ../shared/data/README.md: 1 246 negative samples (108 runs of them).
  CHECK(r.flagged_samples == 1246);
  CHECK(r.out_of_range == 0);
  for (double v : d.Find("Input Speed").values) REQUIRE(v >= 0.0);
  CHECK(std::abs(Sum(d.Find("Input Speed").values) - before) <= 1e-9 * std::abs(before));
}

}  // namespace
}  // namespace derrick::io
