#pragma once

// The sizes a drilling job's inputs can have, for the jobs that read them (fit-rop's bit, optimize's
// bit and limits, a rop_models.json from fit-rop): one bound each, so the three places agree.

#include <optional>
#include <string>

#include "derrick/number_format.h"
#include "derrick/units/units.h"

namespace derrick::app {

/// The bit diameters a job may give: from a slim-hole 2.5 in to a 36 in conductor hole, with room
/// either side. The models take WOB per bit diameter, so 1e-9 in made it 1e13 klb/in (fit-rop
/// "converged" at R² = −1e8) and 0.001 in was optimised without a word.
inline constexpr double kMinBitDiameter = 1.0 * units::kInch, kMaxBitDiameter = 60.0 * units::kInch;

/// "is 0.001 in; expected a bit diameter of 1 ... 60 in (e.g. "8.75 in")", or nullopt for a
/// diameter in range (NaN is out of range).
inline std::optional<std::string> BitDiameterProblem(double diameter_m) {
  if (diameter_m >= kMinBitDiameter && diameter_m <= kMaxBitDiameter) return std::nullopt;
  return "is " + FormatNumber(diameter_m / units::kInch, 6) +
         " in; expected a bit diameter of 1 ... 60 in (e.g. \"8.75 in\"): the models take WOB per bit diameter";
}

}  // namespace derrick::app
