#pragma once

#include <numbers>

// Conversion factors written out here, independently of derrick/units/units.h, so that a wrong
// factor there fails the importer tests: 1 ft = 0.3048 m and 1 lbf = 4.4482216152605 N (both exact
// by definition), 1 rpm = 2π/60 rad/s.
namespace derrick::testing {

inline constexpr double kFt = 0.3048;
inline constexpr double kKlb = 4448.2216152605;  // 1000 lbf in N
inline constexpr double kRpm = 2.0 * std::numbers::pi / 60.0;
// Exact conversions of short decimals: one rounding in the parse, one in the product.
inline constexpr double kRel = 1e-14;

}  // namespace derrick::testing
