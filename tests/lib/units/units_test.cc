#include "derrick/units/units.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "derrick/input_error.h"

namespace derrick::units {
namespace {

using Catch::Matchers::Contains;

// Conversion factors are products of a few exact decimal definitions, so the only error is
// double rounding: a relative tolerance of 1e-12 is loose enough for that and tight enough to
// catch any wrong digit in a constant.
Approx Rel(double x) { return Approx(x).epsilon(1e-12).margin(0.0); }

TEST_CASE("Constants follow from the exact definitions of the pound, foot and gravity", "[units]") {
  // NIST SP 811: 1 lbf = 0.45359237 kg * 9.80665 m/s^2, 1 psi = 1 lbf/in^2, 1 hp = 550 ft.lbf/s.
  CHECK(kPoundForce == Rel(0.45359237 * 9.80665));
  CHECK(kPsi == Rel(kPoundForce / (0.0254 * 0.0254)));
  CHECK(kHorsepower == Rel(550.0 * 0.3048 * kPoundForce));
  CHECK(kPoundPerGallon == Rel(119.826427316897));
  CHECK(kGallonUs == Rel(231.0 * std::pow(0.0254, 3)));  // the US gallon is 231 in^3
  CHECK(kRpm == Rel(2.0 * std::numbers::pi / 60.0));
}

TEST_CASE("Known rig-unit conversions to SI", "[units]") {
  CHECK(ToSi(1.0, "ft/min") == Rel(0.00508));
  CHECK(ToSi(100.0, "ft/h") == Rel(100.0 * 0.3048 / 3600.0));
  CHECK(ToSi(100.0, "ft/hr") == Rel(100.0 * 0.3048 / 3600.0));
  CHECK(ToSi(1.0, "klb") == Rel(4448.2216152605));
  CHECK(ToSi(1.0, "k-lbs") == Rel(4448.2216152605));
  CHECK(ToSi(1.0, "lb") == Rel(4.4482216152605));  // lb is a force in drilling logs
  CHECK(ToSi(1.0, "kdaN") == Rel(1e4));
  CHECK(ToSi(1.0, "tf") == Rel(9806.65));
  CHECK(ToSi(6.0, "rpm") == Rel(0.2 * std::numbers::pi));  // 0.6283 rad/s
  CHECK(ToSi(1.0, "c/s") == Rel(ToSi(60.0, "rpm")));
  CHECK(ToSi(1.0, "Hz") == Rel(2.0 * std::numbers::pi));
  CHECK(ToSi(90.0, "deg") == Rel(std::numbers::pi / 2.0));
  CHECK(ToSi(3200.0, "psi") == Rel(3200.0 * 6894.757293168));  // 22.06 MPa
  CHECK(ToSi(1.0, "bar") == Rel(1e5));
  CHECK(ToSi(1.0, "MPa") == Rel(1e6));
  CHECK(ToSi(1600.0, "hp") == Rel(1600.0 * 745.69987158227));  // 1.193 MW
  CHECK(ToSi(1.0, "ft.lbf") == Rel(0.3048 * 4.4482216152605));
  CHECK(ToSi(10.0, "kft-lbf") == Rel(1e4 * 0.3048 * 4.4482216152605));
  CHECK(ToSi(1.0, "klbf.ft") == Rel(ToSi(1.0, "kft.lbf")));
  CHECK(ToSi(1.0, "kN.m") == Rel(1e3));
  CHECK(ToSi(12.0, "ppg") == Rel(12.0 * 119.826427316897));
  CHECK(ToSi(1.2, "sg") == Rel(1200.0));
  CHECK(ToSi(1.2, "g/cm3") == Rel(1200.0));
  CHECK(ToSi(600.0, "gpm") == Rel(600.0 * 3.785411784e-3 / 60.0));
  CHECK(ToSi(60.0, "L/min") == Rel(1e-3));
  CHECK(ToSi(19.5, "lb/ft") == Rel(19.5 * 0.45359237 / 0.3048));  // 5" drill pipe weight
  CHECK(ToSi(5.0, "in") == Rel(0.127));
  CHECK(ToSi(50.0, "%") == Rel(0.5));
  CHECK(ToSi(2.0, "") == Rel(2.0));
  CHECK(ToSi(2.0, "min") == Rel(120.0));
  // Electrical signals and well-log curves.
  CHECK(ToSi(5.0, "V") == Rel(5.0));
  CHECK(ToSi(250.0, "mV") == Rel(0.25));
  CHECK(ToSi(20.0, "mA") == Rel(0.02));
  CHECK(ToSi(2.5, "OHMM") == Rel(2.5));
  CHECK(ToSi(2.5, "ohm.m") == Rel(2.5));
  CHECK(ToSi(100.0, "us/ft") == Rel(100e-6 / 0.3048));  // sonic slowness
  CHECK(ToSi(80.0, "GAPI") == Rel(80.0));
}

TEST_CASE("Temperatures are affine", "[units]") {
  CHECK(ToSi(0.0, "degC") == Rel(273.15));
  CHECK(ToSi(32.0, "degF") == Rel(273.15));
  CHECK(ToSi(212.0, "degF") == Rel(373.15));
  CHECK(FromSi(ToSi(98.6, "degF"), "degC") == Rel(37.0));
  CHECK(FromSi(0.0, "degF") == Rel(-459.67));
}

TEST_CASE("FromSi inverts ToSi for every spelling", "[units]") {
  const std::string unit =
      GENERATE(as<std::string>{}, "s", "ms", "min", "h", "m", "mm", "cm", "km", "ft", "in", "m/s",
               "ft/s", "ft/min", "ft/h", "m/h", "m/min", "rad", "deg", "rev", "rad/s", "rpm", "c/s",
               "Hz", "deg/s", "N", "kN", "lbf", "lb", "klb", "k-lbs", "klbf", "kdaN", "tf", "N.m",
               "N*m", "Nm", "kN.m", "ft.lbf", "ft-lbf", "kft.lbf", "klbf.ft", "Pa", "kPa", "MPa",
               "bar", "psi", "kg", "lbm", "kg/m", "kg/m3", "g/cm3", "lb/gal", "ppg", "sg", "W",
               "kW", "hp", "m3/s", "L/min", "gal/min", "gpm", "m3/min", "degC", "degF", "K", "1",
               "-", "%", "", "m2", "m4", "N/m", "N.m/rad", "N.m.s/rad", "N.s/m", "kg.m2");
  for (double x : {-1234.5, 0.0, 0.1, 3.0e7}) {
    CHECK(FromSi(ToSi(x, unit), unit) == Approx(x).epsilon(1e-12).margin(1e-9));
  }
}

TEST_CASE("SiUnit names the quantity", "[units]") {
  CHECK(SiUnit("ft/min") == "m/s");
  CHECK(SiUnit("rpm") == "rad/s");
  CHECK(SiUnit("klb") == "N");
  CHECK(SiUnit("ft-lbf") == "N.m");
  CHECK(SiUnit("psi") == "Pa");
  CHECK(SiUnit("ppg") == "kg/m3");
  CHECK(SiUnit("gpm") == "m3/s");
  CHECK(SiUnit("degF") == "K");
  CHECK(SiUnit("%") == "1");
  CHECK(SiUnit("") == "1");
}

TEST_CASE("Spellings are trimmed, and case is forgiven only where it cannot change the unit",
          "[units]") {
  CHECK(&LookupUnit("  ft/min ") == &LookupUnit("ft/min"));
  CHECK(ToSi(1.0, "KPa") == Rel(1e3));  // as in the Utah FORGE export
  CHECK(ToSi(1.0, "RPM") == Rel(kRpm));
  CHECK(ToSi(1.0, "FT/HR") == Rel(kFeetPerHour));
  CHECK(ToSi(1.0, "KLB") == Rel(kKiloPoundForce));
  // mPa (millipascal) and nm (nanometre) are different units, not a lax spelling.
  REQUIRE_THROWS_AS(LookupUnit("mpa"), InputError);
  REQUIRE_THROWS_WITH(LookupUnit("mpa"), Contains("did you mean 'MPa'"));
  REQUIRE_THROWS_AS(LookupUnit("nm"), InputError);
  REQUIRE_THROWS_AS(LookupUnit("MV"), InputError);  // megavolt, not mV
  REQUIRE_THROWS_AS(LookupUnit("ma"), InputError);
}

TEST_CASE("Unknown units throw InputError listing the known ones", "[units]") {
  REQUIRE_THROWS_AS(ToSi(1.0, "xyz"), InputError);
  REQUIRE_THROWS_WITH(ToSi(1.0, "xyz"), Contains("unknown unit 'xyz'") && Contains("known:") &&
                                            Contains("ft/min") && Contains("klb"));
  REQUIRE_THROWS_AS(FromSi(1.0, "furlong"), InputError);
  REQUIRE_THROWS_AS(SiUnit("fathom"), InputError);
  // Ambiguous between long, short and metric ton-force: the user must say "tf".
  REQUIRE_THROWS_AS(LookupUnit("tonf"), InputError);
}

TEST_CASE("CheckSameDimension accepts any unit of the quantity and names the place otherwise",
          "[units]") {
  CHECK_NOTHROW(CheckSameDimension("ft/h", "m/s", "job.toml: rop.unit"));
  CHECK_NOTHROW(CheckSameDimension("m/s", "m/s", "job.toml: rop.unit"));
  CHECK_NOTHROW(CheckSameDimension("klb", "N", "job.toml: wob.unit"));
  REQUIRE_THROWS_AS(CheckSameDimension("rpm", "m/s", "job.toml: rop.unit"), InputError);
  REQUIRE_THROWS_WITH(CheckSameDimension("rpm", "m/s", "job.toml: rop.unit"),
                      Contains("job.toml: rop.unit") && Contains("'rpm'") && Contains("rad/s") &&
                          Contains("m/s") && Contains("ft/min"));
  REQUIRE_THROWS_WITH(
      CheckSameDimension("xyz", "N", "log.csv: column 'WOB'"),
      Contains("log.csv: column 'WOB'") && Contains("unknown unit 'xyz'") && Contains("klb"));
  // The expected unit is a programming decision, not user input.
  REQUIRE_THROWS_AS(CheckSameDimension("rpm", "ft/min", "x"), std::invalid_argument);
}

}  // namespace
}  // namespace derrick::units

namespace derrick::units {
namespace {

TEST_CASE("IsSiUnitString: the SI strings as listed, not other spellings or unknown text", "[units]") {
  for (const char* si : {"m/s", "N.m", "rad/s", "V", "1", "", "kg.m2", "N.m.s/rad"}) {
    INFO(si);
    CHECK(IsSiUnitString(si));
  }
  for (const char* other : {"ft/min", "rpm", "klbf", "furlong", "M/S", "m/s "}) {
    INFO(other);
    CHECK_FALSE(IsSiUnitString(other));
  }
}

}  // namespace
}  // namespace derrick::units
