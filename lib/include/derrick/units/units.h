#pragma once

// Units of measure at the boundary of derrick.
//
// Everything inside derrick is SI: seconds, metres, radians, newtons, pascals, kilograms, watts,
// kelvin. Rig data and job files are not: hook load comes in klb or kdaN, rotary speed in rpm or
// (WITSML) c/s, rate of penetration in ft/h, pump pressure in psi. This header is the one place
// that knows those spellings. Convert once, where a value enters (a job-file key, a CSV column, a
// log curve) and once where it leaves (a report), and never in between.
//
// Two ways to use it:
//
//   1. Compile-time constants, for code and tests that know the unit:
//
//        const double wob = 25.0 * units::kKiloPoundForce;   // 25 klb in N
//        const double rop_ft_per_h = rop / units::kFeetPerHour;
//
//   2. Run-time lookup, for units named in data:
//
//        units::CheckSameDimension(column_unit, "m/s", "job.toml: [scenario] rop.unit");
//        const double rop = units::ToSi(value, column_unit);   // e.g. "ft/h" -> m/s
//
// A unit is affine: si_value = value * scale + offset. Only temperatures have an offset, which is
// why ToSi must not be used on temperature *differences* (1 degC of difference is 1 K, not 274.15
// K).
//
// Spellings are matched after trimming surrounding spaces. An exact match wins. Otherwise a
// case-insensitive match is accepted ("KPa", "RPM", "FT/HR" as in LAS and rig exports), except for
// spellings where case changes the meaning: "MPa" (mPa is millipascal) and "Nm" (nm is nanometre)
// must be written as shown. "Hz" is read as a rotational speed (1 Hz = 1 rev/s = 2*pi rad/s), as
// WITSML logs use it for rotary and pump speeds; a signal frequency in a factory taking
// `frequency_hz` is not a unit conversion and does not go through here.
//
// "lb" is a force (pound-force), as drilling logs use it for WOB and hook load; the mass is "lbm".
// "tonf" is deliberately unknown: it means the long ton-force (9964 N) in NIST usage and the short
// or metric one elsewhere. Write "tf" for the metric tonne-force (9806.65 N).

#include <numbers>
#include <string_view>

namespace derrick::units {

// Time, in s.
inline constexpr double kMillisecond = 1e-3;
inline constexpr double kMinute = 60.0;
inline constexpr double kHour = 3600.0;

// Length, area, volume, in m, m^2, m^3. The foot and inch are the international ones (1959).
inline constexpr double kFoot = 0.3048;
inline constexpr double kInch = 0.0254;
inline constexpr double kGallonUs = 3.785411784e-3;
inline constexpr double kBarrel = 42.0 * kGallonUs;  // oil barrel, 0.158987294928 m^3
inline constexpr double kLitre = 1e-3;

// Speed, in m/s.
inline constexpr double kFeetPerSecond = kFoot;
inline constexpr double kFeetPerMinute = kFoot / kMinute;  // 0.00508 m/s
inline constexpr double kFeetPerHour = kFoot / kHour;
inline constexpr double kMetresPerMinute = 1.0 / kMinute;
inline constexpr double kMetresPerHour = 1.0 / kHour;

// Angle in rad and angular speed in rad/s.
inline constexpr double kDegree = std::numbers::pi / 180.0;
inline constexpr double kRevolution = 2.0 * std::numbers::pi;
inline constexpr double kRpm = kRevolution / kMinute;  // rad/s per rev/min
inline constexpr double kRevPerSecond = kRevolution;   // "c/s" and "Hz" in WITSML logs

// Mass, in kg.
inline constexpr double kPoundMass = 0.45359237;

// Force, in N. The pound-force is exact given the pound and standard gravity.
inline constexpr double kStandardGravity = 9.80665;  // m/s^2
inline constexpr double kPoundForce = 4.4482216152605;
inline constexpr double kKiloPoundForce = 1e3 * kPoundForce;
inline constexpr double kKilogramForce = kStandardGravity;
inline constexpr double kDecaNewton = 10.0;
inline constexpr double kKiloDecaNewton = 1e4;
inline constexpr double kTonneForce = 1e3 * kStandardGravity;  // metric, 9806.65 N

// Torque, in N.m.
inline constexpr double kFootPoundForce = kFoot * kPoundForce;
inline constexpr double kKiloFootPoundForce = 1e3 * kFootPoundForce;

// Pressure, in Pa.
inline constexpr double kPsi = 6894.757293168;
inline constexpr double kBar = 1e5;

// Power, in W. Mechanical (imperial) horsepower.
inline constexpr double kHorsepower = 745.69987158227;

// Density, in kg/m^3. "sg" (specific gravity) is relative to water at 1000 kg/m^3.
inline constexpr double kPoundPerGallon = kPoundMass / kGallonUs;  // 119.826427... kg/m^3
inline constexpr double kWaterDensity = 1000.0;

// Volumetric flow, in m^3/s.
inline constexpr double kGallonPerMinute = kGallonUs / kMinute;
inline constexpr double kLitrePerMinute = kLitre / kMinute;
inline constexpr double kBarrelPerMinute = kBarrel / kMinute;

/// A unit of measure as an affine map to SI: si_value = value * scale + offset.
/// `si` names the SI unit of the quantity ("m/s", "rad/s", "N.m", "1" for dimensionless). Two units
/// measure the same quantity exactly when their `si` strings are equal.
struct Unit {
  double scale;
  double offset;
  std::string_view si;
};

/// The unit spelt `text` (surrounding spaces ignored). The returned reference is to static storage
/// and stays valid for the life of the program.
///
/// Known spellings, by SI unit (case-insensitive unless noted in the file comment above):
///   s:        s, sec, ms, min, h, hr
///   m:        m, mm, cm, km, ft, in
///   m/s:      m/s, ft/s, ft/min, ft/h, ft/hr, m/h, m/hr, m/min, mm/s
///   m/s2:     m/s2, m/s^2, ft/s2
///   rad:      rad, deg, rev
///   rad/s:    rad/s, rpm, rev/min, c/s, rev/s, rps, Hz, deg/s
///   rad/s2:   rad/s2, rad/s^2
///   N:        N, kN, daN, kdaN, lbf, lb, lbs, klb, klbs, k-lbs, klbf, kip, kips, kgf, tf
///   N.m:      N.m, N*m, N-m, Nm, kN.m, kN*m, kNm, ft.lbf, ft-lbf, ft*lbf, lbf.ft, lbf-ft, ft.lb,
///             ft-lb, ft-lbs, kft.lbf, kft-lbf, klbf.ft, klbf-ft, kft.lb, kft-lb, kft-lbs
///   Pa:       Pa, kPa, MPa, bar, psi, ksi
///   kg:       kg, g, lbm
///   kg/m:     kg/m, lbm/ft, lb/ft
///   kg/m3:    kg/m3, kg/m^3, g/cm3, g/cc, lb/gal, lbm/gal, ppg, sg
///   W:        W, kW, MW, hp
///   m3:       m3, L, bbl, bbls, gal
///   m3/s:     m3/s, m3/min, m3/h, L/min, l/min, lpm, liters/min, litres/min, gal/min, gpm, bbl/min
///   K:        K, degC, degF
///   1:        1, -, %, "", unitless
///   m2:       m2, m^2, in2
///   m4:       m4, m^4, in4
///   N/m:      N/m, kN/m, lbf/in, lbf/ft
///   N.m/rad:  N.m/rad, Nm/rad, kN.m/rad
///   N.m.s/rad: N.m.s/rad, Nms/rad
///   N.s/m:    N.s/m, Ns/m, kN.s/m
///   kg.m2:    kg.m2, kg.m^2, kg*m2
///
/// Throws InputError "unknown unit 'xyz' (known: ...)" for any other text.
const Unit& LookupUnit(std::string_view text);

/// value in `unit` -> SI. Throws InputError for an unknown unit.
double ToSi(double value, std::string_view unit);

/// SI -> value in `unit`; the inverse of ToSi. Throws InputError for an unknown unit.
double FromSi(double si_value, std::string_view unit);

/// The SI unit of the quantity `unit` measures, e.g. "m/s" for "ft/min". The view is to static
/// storage. Throws InputError for an unknown unit.
std::string_view SiUnit(std::string_view unit);

/// Whether `unit` is one of the SI strings listed for LookupUnit, spelled as listed ("m/s", "1",
/// ""; not "ft/min" or "furlong"): what a models.json or a grey-box quantity must carry, since
/// derrick's models work in SI and the readers check job units against it.
bool IsSiUnitString(std::string_view unit);

/// Throws InputError unless `unit` is a known unit whose SI unit is `expected_si`, e.g. "rpm" where
/// "m/s" is expected. `where` names the place the unit came from (file and key, or file and column)
/// and starts the message, so that the user can find and fix it.
///
/// `expected_si` comes from code, not from data: it must be one of the SI strings listed for
/// LookupUnit ("m/s", not "ft/min"), or std::invalid_argument is thrown, since that is a bug.
void CheckSameDimension(std::string_view unit, std::string_view expected_si,
                        std::string_view where);

}  // namespace derrick::units
