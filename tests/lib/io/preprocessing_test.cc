#include "derrick/io/preprocessing.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Dataset Make(IndexKind kind, std::vector<double> index, std::vector<Channel> channels, double sample_time = 0.0) {
  Dataset d;
  d.name = "test";
  d.source = "test.csv";
  d.index_kind = kind;
  d.index_name = kind == IndexKind::kTime ? "time" : kind == IndexKind::kDepth ? "depth" : "sample";
  d.index_unit = kind == IndexKind::kTime ? "s" : kind == IndexKind::kDepth ? "m" : "1";
  d.index = std::move(index);
  d.sample_time = sample_time;
  d.channels = std::move(channels);
  d.Validate();
  return d;
}

std::vector<double> Range(size_t n, double start = 0.0, double step = 1.0) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = start + static_cast<double>(i) * step;
  return v;
}

TEST_CASE("SelectSegment keeps the rows in [from, to], both ends included", "[io][preprocessing]") {
  const Dataset d = Make(IndexKind::kTime, Range(11, 0.0, 0.5), {{"x", "m", "m", Range(11, 100.0)}}, 0.5);
  const Dataset s = SelectSegment(d, 1.0, 2.5);
  CHECK(s.index == std::vector<double>{1.0, 1.5, 2.0, 2.5});
  CHECK(s.Find("x").values == std::vector<double>{102, 103, 104, 105});
  CHECK(s.sample_time == 0.5);
  CHECK_THROWS_WITH(SelectSegment(d, 6.0, 7.0), Contains("test.csv") && Contains("from 0 to 5"));
  CHECK_THROWS_WITH(SelectSegment(d, 2.0, 1.0), Contains("from <= to"));
}

// cos(2π K (t - tc) / T) on N samples spanning K whole periods, centred on tc: its mean and its
// least-squares slope are both exactly 0 (the sum of e^{2πiKi/N} over i vanishes, and the cosine
// is even about tc while t - tc is odd), so removing a line from a + b t + cos leaves the cosine.
TEST_CASE("Detrend kLinear of a + b*t + cosine leaves the cosine, kMean removes the mean", "[io][preprocessing]") {
  constexpr size_t kN = 400;
  constexpr double kDt = 0.05;
  constexpr double kPeriods = 5.0;
  const std::vector<double> t = Range(kN, 10.0, kDt);
  const double tc = (t.front() + t.back()) / 2.0;
  std::vector<double> wave(kN), trend(kN), offset(kN);
  for (size_t i = 0; i < kN; ++i) {
    wave[i] = std::cos(2.0 * std::numbers::pi * kPeriods * (t[i] - tc) / (kN * kDt));
    trend[i] = 3.0 - 0.7 * t[i] + wave[i];
    offset[i] = 42.0 + wave[i];
  }
  const Dataset d = Make(IndexKind::kTime, t, {{"trend", "", "", trend}, {"offset", "", "", offset}}, kDt);

  const Dataset lin = Detrend(d, {"trend"}, DetrendMode::kLinear);
  // Sums of 400 terms of size ~10 in double: errors ~1e-12.
  for (size_t i = 0; i < kN; ++i) REQUIRE(lin.Find("trend").values[i] == Approx(wave[i]).margin(1e-10));
  CHECK(lin.Find("offset").values == offset);  // not selected: unchanged
  CHECK(lin.index == t);

  const Dataset mean = Detrend(d, {}, DetrendMode::kMean);
  for (size_t i = 0; i < kN; ++i) REQUIRE(mean.Find("offset").values[i] == Approx(wave[i]).margin(1e-10));
}

TEST_CASE("Detrend leaves NaN out of the fit and in the result", "[io][preprocessing]") {
  // y = 2 + 3t exactly, with one missing sample: the line is still found exactly.
  const Dataset d = Make(IndexKind::kTime, {0, 1, 2, 3, 4}, {{"y", "", "", {2, 5, kNaN, 11, 14}}});
  const Dataset out = Detrend(d, {"y"}, DetrendMode::kLinear);
  const std::vector<double>& y = out.Find("y").values;
  CHECK(std::abs(y[0]) < 1e-12);
  CHECK(std::abs(y[4]) < 1e-12);
  CHECK(std::isnan(y[2]));
  const Dataset one = Make(IndexKind::kTime, {0, 1}, {{"y", "", "", {1, kNaN}}});
  CHECK_THROWS_WITH(Detrend(one, {"y"}, DetrendMode::kLinear), Contains("'y'") && Contains("at least 2"));
  CHECK_THROWS_WITH(Detrend(one, {"nope"}, DetrendMode::kMean), Contains("'nope'"));
}

TEST_CASE("Resample reproduces a linear signal exactly on the new grid", "[io][preprocessing]") {
  // Non-uniform rows of y = 3 + 2t; linear interpolation of a line is the line.
  const std::vector<double> t = {0.0, 0.3, 1.1, 2.0, 2.7, 4.0};
  std::vector<double> y;
  for (double ti : t) y.push_back(3.0 + 2.0 * ti);
  const Dataset d = Make(IndexKind::kTime, t, {{"y", "", "", y}});
  const Dataset r = Resample(d, 0.5);
  REQUIRE(r.rows() == 9);  // 0, 0.5, ..., 4.0: the last row falls on the grid
  CHECK(r.sample_time == 0.5);
  for (size_t g = 0; g < r.rows(); ++g) {
    CHECK(r.index[g] == Approx(0.5 * static_cast<double>(g)).margin(1e-15));
    CHECK(r.Find("y").values[g] == Approx(3.0 + 2.0 * r.index[g]).epsilon(1e-14));
  }
  CHECK(Resample(d, 0.7).rows() == 6);  // 0 .. 3.5; 4.2 would be past the end
  CHECK_THROWS_WITH(Resample(d, 0.0), Contains("step"));
  CHECK_THROWS_WITH(Resample(d, 1e-9), Contains("1e8"));
}

TEST_CASE("Resample: NaN where a neighbour is NaN, the row's value on a coinciding point", "[io][preprocessing]") {
  const Dataset d = Make(IndexKind::kDepth, {0, 1, 2, 3}, {{"y", "", "", {0, 10, kNaN, 30}}});
  const Dataset r = Resample(d, 0.5);
  const std::vector<double>& y = r.Find("y").values;
  REQUIRE(y.size() == 7);
  CHECK(y[1] == 5.0);        // between 0 and 10
  CHECK(y[2] == 10.0);       // on the row, although its right neighbour is NaN
  CHECK(std::isnan(y[3]));   // between 10 and NaN
  CHECK(std::isnan(y[4]));   // on the NaN row
  CHECK(std::isnan(y[5]));
  CHECK(y[6] == 30.0);
  CHECK(r.sample_time == 0.0);  // a depth grid has no sample time

  const Dataset s = Make(IndexKind::kSample, {0, 1, 2, 3, 4}, {{"y", "", "", {0, 1, 2, 3, 4}}}, 0.1);
  const Dataset every_other = Resample(s, 2.0);
  CHECK(every_other.index == std::vector<double>{0, 1, 2});
  CHECK(every_other.Find("y").values == std::vector<double>{0, 2, 4});
  CHECK(every_other.sample_time == Approx(0.2).epsilon(1e-15));
}

TEST_CASE("HandleNulls: interpolate inside (in the index), hold at the ends", "[io][preprocessing]") {
  // Non-uniform index: the interpolation is in the index, not in the row number.
  const Dataset d = Make(IndexKind::kTime, {0, 1, 2, 4, 5, 6},
                         {{"a", "", "", {kNaN, 1, kNaN, 5, kNaN, kNaN}}, {"b", "", "", {7, 7, 7, kNaN, 7, 7}}});
  const Dataset out = HandleNulls(d, NullPolicy::kInterpolate, {"a"});
  // a at t = 2 between (1, 1) and (4, 5): 1 + (2 - 1) / 3 * 4.
  CHECK(out.Find("a").values == std::vector<double>{1, 1, 1.0 + 4.0 / 3.0, 5, 5, 5});
  CHECK(std::isnan(out.Find("b").values[3]));  // not selected
  const Dataset all = HandleNulls(d, NullPolicy::kInterpolate);
  CHECK(all.Find("b").values[3] == 7.0);

  const Dataset empty = Make(IndexKind::kTime, {0, 1}, {{"c", "", "", {kNaN, kNaN}}});
  CHECK_THROWS_WITH(HandleNulls(empty, NullPolicy::kInterpolate), Contains("'c'"));
}

TEST_CASE("HandleNulls: remove rows, or fail on the first null", "[io][preprocessing]") {
  const Dataset d = Make(IndexKind::kTime, {0, 1, 2, 3},
                         {{"a", "", "", {1, kNaN, 3, 4}}, {"b", "", "", {1, 2, 3, kNaN}}}, 1.0);
  const Dataset kept = HandleNulls(d, NullPolicy::kRemoveRows, {"a"});
  CHECK(kept.index == std::vector<double>{0, 2, 3});
  CHECK(std::isnan(kept.Find("b").values[2]));
  CHECK(kept.sample_time == 0.0);  // no longer uniform
  CHECK(HandleNulls(d, NullPolicy::kRemoveRows).rows() == 2);
  // Nulls only in the first and last rows: the rest is one run at the file's step, still uniform.
  const Dataset edges = Make(IndexKind::kTime, {0, 1, 2, 3, 4}, {{"a", "", "", {kNaN, 2, 3, 4, kNaN}}}, 1.0);
  const Dataset trimmed = HandleNulls(edges, NullPolicy::kRemoveRows);
  CHECK(trimmed.index == std::vector<double>{1, 2, 3});
  CHECK(trimmed.sample_time == 1.0);

  CHECK_THROWS_WITH(HandleNulls(d, NullPolicy::kFail), Contains("row 2") && Contains("'a'"));
  CHECK_THROWS_WITH(HandleNulls(d, NullPolicy::kFail, {"b"}), Contains("row 4") && Contains("'b'"));
  const Dataset none = Make(IndexKind::kTime, {0}, {{"a", "", "", {kNaN}}});
  CHECK_THROWS_WITH(HandleNulls(none, NullPolicy::kRemoveRows), Contains("no data") && Contains("nulls = \"interpolate\""));
}

TEST_CASE("Merge concatenates experiments and records where each starts", "[io][preprocessing]") {
  const Dataset e1 =
      Make(IndexKind::kTime, Range(3, 0.0, 0.1), {{"u", "V", "V", {1, 2, 3}}, {"y", "m", "m", {4, 5, 6}}}, 0.1);
  const Dataset e2 =
      Make(IndexKind::kTime, Range(2, 7.0, 0.1), {{"y", "m", "m", {7, 8}}, {"u", "V", "V", {9, 10}}}, 0.1);
  const MergedDataset m = Merge({e1, e2, e1});
  CHECK(m.data.rows() == 8);
  CHECK(m.experiment_starts == std::vector<size_t>{0, 3, 5});
  CHECK(m.data.Find("u").values == std::vector<double>{1, 2, 3, 9, 10, 1, 2, 3});  // matched by name
  CHECK(m.data.sample_time == 0.1);
  for (size_t i = 0; i < m.data.rows(); ++i) CHECK(m.data.index[i] == Approx(0.1 * static_cast<double>(i)));

  // Depth windows that follow each other keep their depths; an overlapping one is shifted.
  const Dataset w1 = Make(IndexKind::kDepth, {100, 101, 102}, {{"x", "", "", {1, 2, 3}}});
  const Dataset w2 = Make(IndexKind::kDepth, {200, 201}, {{"x", "", "", {4, 5}}});
  CHECK(Merge({w1, w2}).data.index == std::vector<double>{100, 101, 102, 200, 201});
  CHECK(Merge({w2, w1}).data.index == std::vector<double>{200, 201, 202, 203, 204});

  CHECK_THROWS_WITH(Merge({}), Contains("no datasets"));
  const Dataset other = Make(IndexKind::kTime, {0}, {{"u", "A", "A", {1}}, {"y", "m", "m", {1}}});
  CHECK_THROWS_WITH(Merge({e1, other}), Contains("experiment 2") && Contains("'u'") && Contains("units"));
  const Dataset fewer = Make(IndexKind::kTime, {0}, {{"u", "V", "V", {1}}});
  CHECK_THROWS_WITH(Merge({e1, fewer}), Contains("experiment 2") && Contains("channels"));
  CHECK_THROWS_WITH(Merge({e1, w1}), Contains("experiment 2") && Contains("index"));
}

}  // namespace
}  // namespace derrick::io
