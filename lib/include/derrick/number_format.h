#pragma once

#include <string>
#include <string_view>

namespace derrick {

/// Formats `value` like printf("%.*g", significant_digits, value), but independent of the C
/// locale (a German locale would otherwise write "0,5" into a CSV file) and with fixed spellings
/// for non-finite values: "nan" (whatever its sign bit), "inf" and "-inf". Every output file of
/// the program formats numbers through this function, so they read back identically everywhere.
std::string FormatNumber(double value, int significant_digits = 10);

/// Appends FormatNumber(value, significant_digits) to `out` without a temporary string; used in
/// the inner loops of the CSV and plot-data writers.
void AppendNumber(std::string& out, double value, int significant_digits = 10);

}  // namespace derrick
