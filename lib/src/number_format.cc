#include "derrick/number_format.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace derrick {

void AppendNumber(std::string& out, double value, int significant_digits) {
  if (std::isnan(value)) {
    out += "nan";
    return;
  }
  if (std::isinf(value)) {
    out += value > 0 ? "inf" : "-inf";
    return;
  }
  if (significant_digits < 1 || significant_digits > 17) {
    throw std::invalid_argument("FormatNumber: significant_digits must be in [1, 17]");
  }
  // %.17g of a double needs at most 24 characters ("-1.2345678901234567e-308").
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, significant_digits);
  if (result.ec != std::errc()) throw std::logic_error("FormatNumber: buffer too small");
  out.append(buffer, result.ptr);
}

std::string FormatNumber(double value, int significant_digits) {
  std::string out;
  AppendNumber(out, value, significant_digits);
  return out;
}

}  // namespace derrick
