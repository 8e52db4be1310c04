#pragma once

// The program's number formatting is the library's (derrick/number_format.h): one spelling of
// every number, in the files the library's checks word and in the files the program writes.
#include <cmath>
#include <cstdio>
#include <string>

#include "derrick/number_format.h"

namespace derrick::app {

using derrick::AppendNumber;
using derrick::FormatNumber;

/// A fit percentage as a figure's title shows it: to 0.1 % (a fit of 1.998e-13 % is 0.0 %), or
/// "-" when it is not finite.
inline std::string FormatFitPercent(double percent) {
  if (!std::isfinite(percent)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", percent);
  return std::string(buf) == "-0.0" ? "0.0" : buf;
}

}  // namespace derrick::app
