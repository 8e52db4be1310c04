#include "support/exact_json.h"

#include <cmath>
#include <limits>
#include <string>

namespace derrick::app {
namespace {
constexpr const char* kTag = "non_finite";
}

nlohmann::json EncodeNonFinite(const nlohmann::json& v) {
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d)) return v;
    return nlohmann::json{{kTag, std::isnan(d) ? "nan" : d > 0 ? "inf" : "-inf"}};
  }
  if (v.is_object() || v.is_array()) {
    nlohmann::json out = v;
    for (auto it = out.begin(); it != out.end(); ++it) *it = EncodeNonFinite(*it);
    return out;
  }
  return v;
}

nlohmann::json DecodeNonFinite(const nlohmann::json& v) {
  if (v.is_object() && v.size() == 1 && v.contains(kTag) && v[kTag].is_string()) {
    const std::string s = v[kTag].get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  if (v.is_object() || v.is_array()) {
    nlohmann::json out = v;
    for (auto it = out.begin(); it != out.end(); ++it) *it = DecodeNonFinite(*it);
    return out;
  }
  return v;
}

}  // namespace derrick::app
