// Non-finite numbers across a JSON message (support/exact_json.h): what a sweep case's collected
// numbers carry from the MPI rank that ran the case to rank 0.

#include "support/exact_json.h"

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

TEST_CASE("NaN and infinities survive a JSON message, at any depth, and finite numbers stay exact", "[support][json]") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const nlohmann::json original = {{"a", nan}, {"b", {1.0 / 3.0, -inf, inf}}, {"c", {{"d", nan}, {"e", "text"}}}, {"f", 7}};
  // The plain text loses them: nlohmann writes null.
  CHECK(nlohmann::json::parse(original.dump())["a"].is_null());
  const nlohmann::json back = DecodeNonFinite(nlohmann::json::parse(EncodeNonFinite(original).dump()));
  CHECK(std::isnan(back["a"].get<double>()));
  CHECK(back["b"][0].get<double>() == 1.0 / 3.0);
  CHECK(back["b"][1].get<double>() == -inf);
  CHECK(back["b"][2].get<double>() == inf);
  CHECK(std::isnan(back["c"]["d"].get<double>()));
  CHECK(back["c"]["e"] == "text");
  CHECK(back["f"] == 7);
  // An object of the user's own that only looks like the tag with another value is left alone.
  const nlohmann::json lookalike = {{"non_finite", "maybe"}};
  CHECK(DecodeNonFinite(lookalike) == lookalike);
}

}  // namespace
}  // namespace derrick::app
