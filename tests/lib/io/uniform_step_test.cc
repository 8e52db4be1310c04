// The one test of a uniform time index (derrick/io/uniform_step.h): its edges, its tolerance on
// both sides, and that an importer and the performance measures agree because they share it.

#include "derrick/io/uniform_step.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"
#include "derrick/metrics/performance.h"

namespace derrick::io {
namespace {

std::vector<double> Clock(size_t n, double dt, double t0 = 0.0) {
  std::vector<double> t(n);
  for (size_t k = 0; k < n; ++k) t[k] = t0 + static_cast<double>(k) * dt;
  return t;
}

TEST_CASE("Fewer than two rows have no step", "[io][uniform_step]") {
  const std::vector<double> none;
  CHECK(MeasureStepSpacing(none).step == 0.0);
  CHECK_FALSE(MeasureStepSpacing(none).uniform());
  CHECK(UniformStep(none) == 0.0);

  const std::vector<double> one = {3.0};  // a one-row column
  CHECK(MeasureStepSpacing(one).step == 0.0);
  CHECK(MeasureStepSpacing(one).departure == 0);
  CHECK_FALSE(MeasureStepSpacing(one).uniform());
  CHECK(UniformStep(one) == 0.0);

  CHECK(UniformStep(std::vector<double>{3.0, 3.5}) == 0.5);  // two rows: one step, uniform
}

TEST_CASE("A computed clock t0 + k*dt is uniform, with dt as its step", "[io][uniform_step]") {
  for (const double dt : {1e-4, 1e-3, 0.01, 1.0 / 3.0, 60.0}) {
    INFO("dt = " << dt);
    const std::vector<double> t = Clock(100001, dt, 1234.5);
    const StepSpacing s = MeasureStepSpacing(t);
    CHECK(s.uniform());
    CHECK(s.departure == 0);
    // The mean of 1e5 steps of a rounded clock: dt to a few ulps of the end time over the span.
    CHECK(s.step == Approx(dt).epsilon(1e-12));
    CHECK(UniformStep(t) == s.step);
  }
}

TEST_CASE("The tolerance is 1e-6 of the mean step, on either side", "[io][uniform_step]") {
  const double dt = 0.01;
  for (const size_t k : {size_t{1}, size_t{500}, size_t{999}}) {  // the first, a middle and the last step
    INFO("row " << k);
    std::vector<double> inside = Clock(1000, dt);
    // Shifting rows k, k+1, ... by d lengthens step k alone by d (and the mean by d/999).
    for (size_t j = k; j < inside.size(); ++j) inside[j] += 0.4 * kUniformStepTolerance * dt;
    CHECK(MeasureStepSpacing(inside).uniform());

    std::vector<double> outside = Clock(1000, dt);
    for (size_t j = k; j < outside.size(); ++j) outside[j] += 3.0 * kUniformStepTolerance * dt;
    const StepSpacing s = MeasureStepSpacing(outside);
    CHECK_FALSE(s.uniform());
    CHECK(s.departure == k);
    CHECK(UniformStep(outside) == 0.0);
  }
}

TEST_CASE("The step is the mean, not the first step", "[io][uniform_step]") {
  // Times written with 9 decimals: each value is off by up to 5e-10, so the first step alone is
  // off by up to 1e-9 (1e-7 of dt); the mean over 1e4 steps is within 1e-13 of dt.
  const double dt = 0.01 / 3.0;
  std::vector<double> t = Clock(10001, dt);
  for (double& v : t) v = std::round(v * 1e9) / 1e9;
  const StepSpacing s = MeasureStepSpacing(t);
  REQUIRE(s.uniform());
  CHECK(std::abs(s.step - dt) < 1e-13);
  CHECK(std::abs((t[1] - t[0]) - dt) > 1e-11);  // the first step is the worse estimate
}

TEST_CASE("Rows that do not increase, or hold NaN or infinity, are not uniform", "[io][uniform_step]") {
  CHECK_FALSE(MeasureStepSpacing(std::vector<double>{1.0, 1.0, 1.0}).uniform());  // step 0
  CHECK_FALSE(MeasureStepSpacing(std::vector<double>{3.0, 2.0, 1.0}).uniform());  // decreasing
  CHECK(MeasureStepSpacing(std::vector<double>{3.0, 2.0, 1.0}).step == -1.0);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const StepSpacing hole = MeasureStepSpacing(std::vector<double>{0.0, 1.0, nan, 3.0});
  CHECK_FALSE(hole.uniform());  // a NaN step compares false with everything: it must not pass
  CHECK(hole.departure == 2);
  CHECK_FALSE(MeasureStepSpacing(std::vector<double>{0.0, 1.0, inf}).uniform());
  CHECK_FALSE(MeasureStepSpacing(std::vector<double>{nan, 1.0}).uniform());

  // Back and forth with the right mean: uniform on average, not row by row.
  const StepSpacing zigzag = MeasureStepSpacing(std::vector<double>{0.0, 2.0, 1.0, 3.0});
  CHECK(zigzag.step == 1.0);
  CHECK_FALSE(zigzag.uniform());
  CHECK(zigzag.departure == 1);
}

TEST_CASE("An importer and the metrics agree on the same index because they share the test",
          "[io][uniform_step][metrics]") {
  // 0.4e-6 and 3e-6 of dt on row 2: the CSV reader's sample_time and ComputePerformance's
  // acceptance must flip together.
  for (const double offset : {0.4e-6, 3e-6}) {
    INFO("offset " << offset << " of dt");
    std::vector<double> t = Clock(6, 0.5);
    for (size_t j = 2; j < t.size(); ++j) t[j] += offset * 0.5;
    std::string text = "t [s],e\n";
    for (const double v : t) {
      char row[64];
      std::snprintf(row, sizeof(row), "%.17g,1\n", v);
      text += row;
    }
    CsvOptions options;
    options.index_column = "t";
    const Dataset d = ParseCsvDataset(text, "agree.csv", options);
    const std::vector<double> e(t.size(), 1.0);
    if (offset < kUniformStepTolerance) {
      CHECK(d.sample_time == Approx(0.5).epsilon(1e-6));
      CHECK_NOTHROW(metrics::ComputePerformance(d.index, e, {}));
    } else {
      CHECK(d.sample_time == 0.0);
      CHECK_THROWS_AS(metrics::ComputePerformance(d.index, e, {}), InputError);
    }
  }
}

}  // namespace
}  // namespace derrick::io
