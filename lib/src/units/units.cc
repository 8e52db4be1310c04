#include "derrick/units/units.h"

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "derrick/input_error.h"
#include "derrick/io/text.h"

namespace derrick::units {
namespace {

struct Spelling {
  std::string_view text;
  Unit unit;
  // False where a case change means a different unit (MPa/mPa, Nm/nm, MW/mW): such spellings
  // only match exactly, so a lower-case slip is an error instead of a factor 1e9.
  bool any_case = true;
};

constexpr double kDegFScale = 5.0 / 9.0;
constexpr double kZeroCelsius = 273.15;

// Grouped by SI unit, the SI spelling first in each group; the error message for an unknown unit
// and the hint for a wrong dimension list the spellings in this order.
constexpr std::array kSpellings = {
    // Time.
    Spelling{"s", {1.0, 0.0, "s"}},
    Spelling{"sec", {1.0, 0.0, "s"}},
    Spelling{"ms", {kMillisecond, 0.0, "s"}},
    Spelling{"min", {kMinute, 0.0, "s"}},
    Spelling{"h", {kHour, 0.0, "s"}},
    Spelling{"hr", {kHour, 0.0, "s"}},
    // Length.
    Spelling{"m", {1.0, 0.0, "m"}},
    Spelling{"mm", {1e-3, 0.0, "m"}},
    Spelling{"cm", {1e-2, 0.0, "m"}},
    Spelling{"km", {1e3, 0.0, "m"}},
    Spelling{"ft", {kFoot, 0.0, "m"}},
    Spelling{"in", {kInch, 0.0, "m"}},
    // Speed.
    Spelling{"m/s", {1.0, 0.0, "m/s"}},
    Spelling{"ft/s", {kFeetPerSecond, 0.0, "m/s"}},
    Spelling{"ft/min", {kFeetPerMinute, 0.0, "m/s"}},
    Spelling{"ft/h", {kFeetPerHour, 0.0, "m/s"}},
    Spelling{"ft/hr", {kFeetPerHour, 0.0, "m/s"}},
    Spelling{"m/h", {kMetresPerHour, 0.0, "m/s"}},
    Spelling{"m/hr", {kMetresPerHour, 0.0, "m/s"}},
    Spelling{"m/min", {kMetresPerMinute, 0.0, "m/s"}},
    Spelling{"mm/s", {1e-3, 0.0, "m/s"}},
    // Acceleration.
    Spelling{"m/s2", {1.0, 0.0, "m/s2"}},
    Spelling{"m/s^2", {1.0, 0.0, "m/s2"}},
    Spelling{"ft/s2", {kFoot, 0.0, "m/s2"}},
    // Angle.
    Spelling{"rad", {1.0, 0.0, "rad"}},
    Spelling{"deg", {kDegree, 0.0, "rad"}},
    Spelling{"rev", {kRevolution, 0.0, "rad"}},
    // Angular speed.
    Spelling{"rad/s", {1.0, 0.0, "rad/s"}},
    Spelling{"rpm", {kRpm, 0.0, "rad/s"}},
    Spelling{"rev/min", {kRpm, 0.0, "rad/s"}},
    Spelling{"c/s", {kRevPerSecond, 0.0, "rad/s"}},
    Spelling{"rev/s", {kRevPerSecond, 0.0, "rad/s"}},
    Spelling{"rps", {kRevPerSecond, 0.0, "rad/s"}},
    Spelling{"Hz", {kRevPerSecond, 0.0, "rad/s"}},
    Spelling{"deg/s", {kDegree, 0.0, "rad/s"}},
    // Angular acceleration.
    Spelling{"rad/s2", {1.0, 0.0, "rad/s2"}},
    Spelling{"rad/s^2", {1.0, 0.0, "rad/s2"}},
    // Force.
    Spelling{"N", {1.0, 0.0, "N"}},
    Spelling{"kN", {1e3, 0.0, "N"}},
    Spelling{"daN", {kDecaNewton, 0.0, "N"}},
    Spelling{"kdaN", {kKiloDecaNewton, 0.0, "N"}},
    Spelling{"lbf", {kPoundForce, 0.0, "N"}},
    Spelling{"lb", {kPoundForce, 0.0, "N"}},
    Spelling{"lbs", {kPoundForce, 0.0, "N"}},
    Spelling{"klb", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"klbs", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"k-lbs", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"klbf", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"kip", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"kips", {kKiloPoundForce, 0.0, "N"}},
    Spelling{"kgf", {kKilogramForce, 0.0, "N"}},
    Spelling{"tf", {kTonneForce, 0.0, "N"}},
    // Torque.
    Spelling{"N.m", {1.0, 0.0, "N.m"}},
    Spelling{"N*m", {1.0, 0.0, "N.m"}},
    Spelling{"N-m", {1.0, 0.0, "N.m"}},
    Spelling{"Nm", {1.0, 0.0, "N.m"}, false},
    Spelling{"kN.m", {1e3, 0.0, "N.m"}},
    Spelling{"kN*m", {1e3, 0.0, "N.m"}},
    Spelling{"kNm", {1e3, 0.0, "N.m"}},
    Spelling{"ft.lbf", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"ft-lbf", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"ft*lbf", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"lbf.ft", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"lbf-ft", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"ft.lb", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"ft-lb", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"ft-lbs", {kFootPoundForce, 0.0, "N.m"}},
    Spelling{"kft.lbf", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"kft-lbf", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"klbf.ft", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"klbf-ft", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"kft.lb", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"kft-lb", {kKiloFootPoundForce, 0.0, "N.m"}},
    Spelling{"kft-lbs", {kKiloFootPoundForce, 0.0, "N.m"}},
    // Pressure.
    Spelling{"Pa", {1.0, 0.0, "Pa"}},
    Spelling{"kPa", {1e3, 0.0, "Pa"}},
    Spelling{"MPa", {1e6, 0.0, "Pa"}, false},
    Spelling{"bar", {kBar, 0.0, "Pa"}},
    Spelling{"psi", {kPsi, 0.0, "Pa"}},
    Spelling{"ksi", {1e3 * kPsi, 0.0, "Pa"}},
    // Mass.
    Spelling{"kg", {1.0, 0.0, "kg"}},
    Spelling{"g", {1e-3, 0.0, "kg"}},
    Spelling{"lbm", {kPoundMass, 0.0, "kg"}},
    // Mass per length (pipe weight).
    Spelling{"kg/m", {1.0, 0.0, "kg/m"}},
    Spelling{"lbm/ft", {kPoundMass / kFoot, 0.0, "kg/m"}},
    Spelling{"lb/ft", {kPoundMass / kFoot, 0.0, "kg/m"}},
    // Density.
    Spelling{"kg/m3", {1.0, 0.0, "kg/m3"}},
    Spelling{"kg/m^3", {1.0, 0.0, "kg/m3"}},
    Spelling{"g/cm3", {1e3, 0.0, "kg/m3"}},
    Spelling{"g/cc", {1e3, 0.0, "kg/m3"}},
    Spelling{"lb/gal", {kPoundPerGallon, 0.0, "kg/m3"}},
    Spelling{"lbm/gal", {kPoundPerGallon, 0.0, "kg/m3"}},
    Spelling{"ppg", {kPoundPerGallon, 0.0, "kg/m3"}},
    Spelling{"sg", {kWaterDensity, 0.0, "kg/m3"}},
    // Power.
    Spelling{"W", {1.0, 0.0, "W"}},
    Spelling{"kW", {1e3, 0.0, "W"}},
    Spelling{"MW", {1e6, 0.0, "W"}, false},
    Spelling{"hp", {kHorsepower, 0.0, "W"}},
    // Volume.
    Spelling{"m3", {1.0, 0.0, "m3"}},
    Spelling{"L", {kLitre, 0.0, "m3"}},
    Spelling{"bbl", {kBarrel, 0.0, "m3"}},
    Spelling{"bbls", {kBarrel, 0.0, "m3"}},
    Spelling{"gal", {kGallonUs, 0.0, "m3"}},
    // Volumetric flow.
    Spelling{"m3/s", {1.0, 0.0, "m3/s"}},
    Spelling{"m3/min", {1.0 / kMinute, 0.0, "m3/s"}},
    Spelling{"m3/h", {1.0 / kHour, 0.0, "m3/s"}},
    Spelling{"L/min", {kLitrePerMinute, 0.0, "m3/s"}},
    Spelling{"lpm", {kLitrePerMinute, 0.0, "m3/s"}},
    Spelling{"liters/min", {kLitrePerMinute, 0.0, "m3/s"}},
    Spelling{"litres/min", {kLitrePerMinute, 0.0, "m3/s"}},
    Spelling{"gal/min", {kGallonPerMinute, 0.0, "m3/s"}},
    Spelling{"gpm", {kGallonPerMinute, 0.0, "m3/s"}},
    Spelling{"bbl/min", {kBarrelPerMinute, 0.0, "m3/s"}},
    // Temperature (absolute; see the header about differences).
    Spelling{"K", {1.0, 0.0, "K"}},
    Spelling{"degC", {1.0, kZeroCelsius, "K"}},
    Spelling{"degF", {kDegFScale, kZeroCelsius - 32.0 * kDegFScale, "K"}},
    // Dimensionless.
    Spelling{"1", {1.0, 0.0, "1"}},
    Spelling{"-", {1.0, 0.0, "1"}},
    Spelling{"%", {0.01, 0.0, "1"}},
    Spelling{"", {1.0, 0.0, "1"}},
    Spelling{"unitless", {1.0, 0.0, "1"}},
    // Area and second moment of area.
    Spelling{"m2", {1.0, 0.0, "m2"}},
    Spelling{"m^2", {1.0, 0.0, "m2"}},
    Spelling{"in2", {kInch * kInch, 0.0, "m2"}},
    Spelling{"m4", {1.0, 0.0, "m4"}},
    Spelling{"m^4", {1.0, 0.0, "m4"}},
    Spelling{"in4", {kInch * kInch * kInch * kInch, 0.0, "m4"}},
    // Stiffness and damping, translational and torsional; inertia.
    Spelling{"N/m", {1.0, 0.0, "N/m"}},
    Spelling{"kN/m", {1e3, 0.0, "N/m"}},
    Spelling{"lbf/in", {kPoundForce / kInch, 0.0, "N/m"}},
    Spelling{"lbf/ft", {kPoundForce / kFoot, 0.0, "N/m"}},
    Spelling{"N.m/rad", {1.0, 0.0, "N.m/rad"}},
    Spelling{"Nm/rad", {1.0, 0.0, "N.m/rad"}, false},
    Spelling{"kN.m/rad", {1e3, 0.0, "N.m/rad"}},
    Spelling{"N.m.s/rad", {1.0, 0.0, "N.m.s/rad"}},
    Spelling{"Nms/rad", {1.0, 0.0, "N.m.s/rad"}, false},
    Spelling{"N.s/m", {1.0, 0.0, "N.s/m"}},
    Spelling{"Ns/m", {1.0, 0.0, "N.s/m"}, false},
    Spelling{"kN.s/m", {1e3, 0.0, "N.s/m"}},
    Spelling{"kg.m2", {1.0, 0.0, "kg.m2"}},
    Spelling{"kg.m^2", {1.0, 0.0, "kg.m2"}},
    Spelling{"kg*m2", {1.0, 0.0, "kg.m2"}},
    // Electrical: the sensors' and actuators' own signals (the cascaded-tanks rig logs volts), and
    // the resistivity and energy curves of well logs.
    Spelling{"V", {1.0, 0.0, "V"}},
    Spelling{"mV", {1e-3, 0.0, "V"}, false},
    Spelling{"A", {1.0, 0.0, "A"}, false},
    Spelling{"mA", {1e-3, 0.0, "A"}, false},
    Spelling{"ohm.m", {1.0, 0.0, "ohm.m"}},
    Spelling{"ohmm", {1.0, 0.0, "ohm.m"}},
    Spelling{"J", {1.0, 0.0, "J"}},
    Spelling{"kJ", {1e3, 0.0, "J"}},
    // Sonic slowness.
    Spelling{"s/m", {1.0, 0.0, "s/m"}},
    Spelling{"us/ft", {1e-6 / kFoot, 0.0, "s/m"}},
    Spelling{"us/m", {1e-6, 0.0, "s/m"}},
    // Reciprocal speed: the Stribeck decay gamma_b of (3.61), exp(-gamma_b |omega|).
    Spelling{"s/rad", {1.0, 0.0, "s/rad"}},
    Spelling{"s/rev", {1.0 / kRevolution, 0.0, "s/rad"}},
    Spelling{"min/rev", {kMinute / kRevolution, 0.0, "s/rad"}},
    // Gamma ray in API units: a count scale with no SI form, kept as is.
    Spelling{"gAPI", {1.0, 0.0, "gAPI"}},
    Spelling{"API", {1.0, 0.0, "gAPI"}},
};

using io::EqualsIgnoringCase;
using io::Trim;
using io::Shown;  // a unit's spelling comes from a file or a job: quoted and cut like any field

// nullptr when unknown; never throws, so that callers can word their own error.
const Spelling* FindSpelling(std::string_view text) {
  const std::string_view key = Trim(text);
  for (const Spelling& s : kSpellings) {
    if (s.text == key) return &s;
  }
  for (const Spelling& s : kSpellings) {
    if (s.any_case && EqualsIgnoringCase(s.text, key)) return &s;
  }
  return nullptr;
}

// "s, sec, ms, ..." for one SI unit, or every spelling grouped by SI unit ("...; m, mm, ...").
std::string KnownSpellings(std::string_view only_si = {}) {
  std::string out;
  std::string_view group;
  for (const Spelling& s : kSpellings) {
    if (!only_si.empty() && s.unit.si != only_si) continue;
    if (!out.empty()) out += (s.unit.si == group) ? ", " : "; ";
    group = s.unit.si;
    out += s.text.empty() ? std::string("\"\"") : std::string(s.text);
  }
  return out;
}

std::string UnknownUnitMessage(std::string_view text, bool list_known) {
  std::string message = "unknown unit " + Shown(text);
  const std::string_view key = Trim(text);
  for (const Spelling& s : kSpellings) {
    if (!s.any_case && EqualsIgnoringCase(s.text, key)) {
      message += " (did you mean " + Shown(s.text) + "? its case matters)";
      break;
    }
  }
  if (list_known) message += " (known: " + KnownSpellings() + ")";
  return message;
}

}  // namespace

const Unit& LookupUnit(std::string_view text) {
  const Spelling* s = FindSpelling(text);
  if (s == nullptr) throw InputError(UnknownUnitMessage(text, /*list_known=*/true));
  return s->unit;
}

double ToSi(double value, std::string_view unit) {
  const Unit& u = LookupUnit(unit);
  return value * u.scale + u.offset;
}

double FromSi(double si_value, std::string_view unit) {
  const Unit& u = LookupUnit(unit);
  return (si_value - u.offset) / u.scale;
}

std::string_view SiUnit(std::string_view unit) { return LookupUnit(unit).si; }

bool IsSiUnitString(std::string_view unit) {
  if (unit.empty()) return true;  // no unit given: the readers take it as "1"
  const Spelling* s = FindSpelling(unit);
  return s != nullptr && s->text == unit && s->unit.si == unit;
}

void CheckSameDimension(std::string_view unit, std::string_view expected_si,
                        std::string_view where) {
  const Spelling* expected = FindSpelling(expected_si);
  if (expected == nullptr || expected->text != expected_si || expected->unit.si != expected_si) {
    throw std::invalid_argument("CheckSameDimension: " + Shown(expected_si) +
                                " is not an SI unit string of derrick::units");
  }
  const std::string prefix = where.empty() ? std::string() : std::string(where) + ": ";
  const Spelling* given = FindSpelling(unit);
  if (given == nullptr) {
    throw InputError(prefix + UnknownUnitMessage(unit, /*list_known=*/false) +
                     "; expected a unit of " + std::string(expected_si) + " (" +
                     KnownSpellings(expected_si) + ")");
  }
  if (given->unit.si != expected_si) {
    throw InputError(prefix + "unit " + Shown(unit) + " measures " + std::string(given->unit.si) +
                     ", expected a unit of " + std::string(expected_si) + " (" +
                     KnownSpellings(expected_si) + ")");
  }
}

}  // namespace derrick::units
