#include <catch2/catch.hpp>
#include <string>

#include "derrick/model/rig_params.h"
#include "derrick/units/units.h"

namespace derrick::model {
namespace {

// A job writes an override with a unit ("1 s/rad") that the reader checks against the table's: a
// unit string the units library does not know made every value of that key fail (stribeck_decay,
// whose s/rad was missing), so each key's unit must be one of derrick's SI strings.
TEST_CASE("every [rig.override] key's unit is an SI unit string derrick knows", "[rig]") {
  for (const RigParamEntry& e : RigParamTable()) {
    INFO(std::string(e.key) + " [" + std::string(e.unit) + "]");
    CHECK(units::IsSiUnitString(e.unit));
    CHECK_NOTHROW(units::CheckSameDimension(e.unit, e.unit, e.key));
  }
}

TEST_CASE("the Stribeck decay (3.61) converts from reciprocal rotary speeds", "[rig][units]") {
  // exp(-gamma_b |omega|): gamma_b in s/rad; 1 s/rev = 1/(2 pi) s/rad, 1 min/rev = 60/(2 pi) s/rad.
  CHECK(units::ToSi(1.0, "s/rev") == Approx(1.0 / (2.0 * 3.14159265358979323846)).epsilon(1e-14));
  CHECK(units::ToSi(1.0, "min/rev") == Approx(60.0 / (2.0 * 3.14159265358979323846)).epsilon(1e-14));
}

}  // namespace
}  // namespace derrick::model
