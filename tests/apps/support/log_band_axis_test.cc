// The Bode magnitude's log axis and its band's lower edge (support/log_band_axis.h), on bands whose
// clipping is known by construction.

#include "support/log_band_axis.h"

#include <cmath>

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("a band's lower edge at or below 0 runs along the axis's bottom, a decade below the response", "[app][plot]") {
  const std::vector<double> centre = {2.0, 1.0, 0.5, 1.0};
  std::vector<double> lower = {1.5, -0.2, 0.0, 0.8};
  const std::vector<double> upper = {2.5, 2.2, 1.0, 1.2};
  const LogBandAxis axis = FitLogBandAxis(centre, lower, upper);
  REQUIRE(axis.range);
  CHECK(axis.range->first == Approx(0.05));  // a tenth of the lowest response, 0.5
  CHECK(axis.range->second == Approx(5.0));  // twice the band's top, 2.5
  CHECK_FALSE(axis.peak_cut);
  CHECK(axis.lower_clipped);
  CHECK(lower == std::vector<double>{1.5, 0.05, 0.05, 0.8});
}

TEST_CASE("a band inside the axis is left as it is", "[app][plot]") {
  const std::vector<double> centre = {2.0, 1.0};
  std::vector<double> lower = {1.0, 0.5};
  const LogBandAxis axis = FitLogBandAxis(centre, lower, {3.0, 1.5});
  CHECK_FALSE(axis.lower_clipped);
  CHECK(lower == std::vector<double>{1.0, 0.5});
}

TEST_CASE("a spike of many decades is cut off the axis and the lower edge below the cut is clipped to it", "[app][plot]") {
  const std::vector<double> centre = {1.0, 1.0, 1e7, 1.0, 0.9};
  std::vector<double> lower = {0.5, 0.1, 1e6, 0.2, 0.2};
  const LogBandAxis axis = FitLogBandAxis(centre, lower, {2, 2, 2e7, 2, 2});
  REQUIRE(axis.range);
  CHECK(axis.peak_cut);
  CHECK(axis.range->first == Approx(0.3));     // a third of the lowest, 0.9
  CHECK(axis.range->second == Approx(1000.0));  // 1000 x the median, 1
  CHECK(axis.lower_clipped);
  CHECK(lower == std::vector<double>{0.5, 0.3, 1e6, 0.3, 0.3});
}

TEST_CASE("without a positive response the floor is the lowest positive lower edge, and a break in the edge stays a break", "[app][plot]") {
  const std::vector<double> centre = {0.0, 0.0, 0.0};
  std::vector<double> lower = {0.4, -1.0, NAN};
  const LogBandAxis axis = FitLogBandAxis(centre, lower, {1.0, 1.0, 1.0});
  REQUIRE(axis.range);
  CHECK(axis.range->first == Approx(0.4));
  CHECK(axis.range->second == Approx(2.0));
  CHECK(axis.lower_clipped);
  CHECK(lower[0] == 0.4);
  CHECK(lower[1] == 0.4);
  CHECK(std::isnan(lower[2]));
}

}  // namespace
}  // namespace derrick::app
