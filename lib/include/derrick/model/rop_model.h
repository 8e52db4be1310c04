#pragma once

// Rate-of-penetration models and the tooth-wear and bit-run economics of 3.6–3.7, templated on the
// scalar so that the optimiser differentiates them (DESIGN.md §3).
//
// The Bourgoyne–Young model (3.37), Table 3.1: ROP = f1·f2·…·f8, with the coefficients a1 … a8 defined
// in oilfield units (ROP in ft/h, depth in ft, WOB per bit diameter in klb/in, rotary speed in rpm,
// pore-pressure gradient and ECD in lb/gal, jet impact force in lbf). The functions below take SI and
// convert at their boundary, so that everything around them is SI:
//
//   f1 = e^(2.303·a1)                                  formation strength
//   f2 = e^(2.303·a2·(TVDN − TVD))                     depth, compaction (TVDN = 10 000 ft)
//   f3 = e^(2.303·a3·TVD^0.69·(EPP − EPPN))            pore pressure (EPPN = 9 lb/gal)
//   f4 = e^(2.303·a4·TVD·(EPP − ECD))                  differential pressure
//   f5 = ((W/d − (W/d)t) / ((W/d)N − (W/d)t))^a5       bit weight ((W/d)N = 4 klb/in)
//   f6 = (N/NN)^a6                                     rotary speed (NN = 100 rpm)
//   f7 = e^(−a7·h)                                     tooth wear h ∈ [0, 1]
//   f8 = (Fj/FjN)^a8                                   jet impact force (FjN = 1000 lbf)
//
// f3 follows the textbook (Bourgoyne et al., Applied Drilling Engineering, 5.7) with TVD^0.69; the
// thesis prints "TVD∙0.69". Bingham's ROP = K·(W/d)^a5·N (a6 = 1) and Warren's
// ROP = (a·S²·d³/(N^b·W²) + c/(N·d))^−1 are the simpler alternatives fitted by `derrick fit-rop`.

#include <array>
#include <cmath>
#include <string>

#include "derrick/units/units.h"

namespace derrick::model {

/// a1 … a8 of (3.37) as the thesis (Appendix A) or a fit gives them.
struct BourgoyneYoungCoefficients {
  std::array<double, 8> a{3.91, 9.45e-5, 6.86e-4, 8.64e-5, 0.37, 2.23, 0.025, 0.67};  ///< Appendix A
};

/// The normalisations of Table 3.1, in the oilfield units the coefficients are defined in.
struct BourgoyneYoungNormals {
  double normal_depth_ft = 10000.0;        ///< TVDN
  double normal_pore_gradient_ppg = 9.0;   ///< EPPN
  double wob_per_diameter_klb_in = 4.0;    ///< (W/d)N
  double threshold_klb_in = 0.0;           ///< (W/d)t, the WOB per inch below which the bit does not drill
  double rotary_speed_rpm = 100.0;         ///< NN
  double jet_force_lbf = 1000.0;           ///< FjN
};

/// The drilling conditions of one interval, SI. WOB and rotary speed are what the optimiser moves.
template <typename T>
struct BitConditions {
  T wob;                        ///< N
  T rotary_speed;               ///< rad/s
  T tooth_wear = T(0.0);        ///< h, fraction
  double depth = 3048.0;        ///< m, true vertical depth
  double bit_diameter = 0.2159;  ///< m (8.5 in)
  double pore_gradient = 9.0 * 119.826427316897;  ///< kg/m³ equivalent mud weight of the pore pressure (9 ppg)
  double ecd = 9.0 * 119.826427316897;            ///< kg/m³ equivalent circulating density
  double jet_force = 4448.2216152605;             ///< N (1000 lbf)
};

/// (3.37): the Bourgoyne–Young ROP, m/s. Below the threshold weight f5 has no real power; the model
/// is then not defined, and T(0) is returned for W/d ≤ (W/d)t (the bit does not drill).
template <typename T>
T BourgoyneYoungRop(const BourgoyneYoungCoefficients& c, const BourgoyneYoungNormals& n, const BitConditions<T>& x) {
  using std::exp;
  using std::pow;
  const double tvd = x.depth / units::kFoot;
  const double ppg = 119.826427316897;  // kg/m³ per lb/gal
  const double epp = x.pore_gradient / ppg, ecd = x.ecd / ppg;
  const auto& a = c.a;
  const double ln10 = 2.303;  // as printed in Table 3.1
  const double log_f1to4 = ln10 * (a[0] + a[1] * (n.normal_depth_ft - tvd) +
                                   a[2] * std::pow(tvd, 0.69) * (epp - n.normal_pore_gradient_ppg) + a[3] * tvd * (epp - ecd));
  const T w_per_d = x.wob / units::kKiloPoundForce / (x.bit_diameter / units::kInch);
  const T excess = w_per_d - n.threshold_klb_in;
  if (!(excess > T(0.0))) return T(0.0);
  const T f5 = pow(excess / (n.wob_per_diameter_klb_in - n.threshold_klb_in), a[4]);
  const T f6 = pow(x.rotary_speed / units::kRpm / n.rotary_speed_rpm, a[5]);
  const T f7 = exp(-a[6] * x.tooth_wear);
  const double f8 = std::pow(x.jet_force / units::kPoundForce / n.jet_force_lbf, a[7]);
  return exp(T(log_f1to4)) * f5 * f6 * f7 * T(f8) * units::kFeetPerHour;
}

/// (3.38) in the textbook form (coefficient a5 in front of H1; the thesis prints a3, parameters.md):
/// the WOB per bit diameter, klb/in, that minimises the cost per foot of a bit run to total tooth
/// wear when WOB and rotary speed are both free,
///   (W/d)opt = (a5·H1·(W/d)max + a6·(W/d)t) / (a5·H1 + a6).
double OptimumWobPerDiameter(const BourgoyneYoungCoefficients& c, double h1, double max_wob_per_diameter_klb_in,
                             double threshold_klb_in);

/// The tooth-wear model of the Bourgoyne–Young bit economics (Applied Drilling Engineering 5.7):
///   dh/dt = (1/τH)·(N/60)^H1·((W/d)max − 4)/((W/d)max − W/d)·(1 + H2/2)/(1 + H2·h),
/// with τH the formation abrasiveness (hours to wear a tooth out at 60 rpm and 4 klb/in), and the
/// H1, H2 and (W/d)max of the bit type.
struct ToothWearModel {
  double abrasiveness_h = 20.0;          ///< τH, h
  double h1 = 1.84;                      ///< rotary-speed exponent of the wear rate
  double h2 = 6.5;                       ///< tooth-geometry constant
  double max_wob_per_diameter = 7.0;     ///< (W/d)max, klb/in: the teeth fail at this weight
  double final_wear = 1.0;               ///< hf, the wear at which the bit is pulled
};

/// The bit's cost and the rig's: the cost per foot (Cb + Cr·(tb + tt)) / ΔD of 1.4 of the textbook.
struct DrillingCosts {
  double bit_cost = 5000.0;     ///< Cb, $
  double rig_rate = 1500.0;     ///< Cr, $/h
  double trip_time_h = 10.0;    ///< tt, h (trip and connection time of the run)
};

/// Bit life tb (s) and footage ΔD (m) of a run from h = 0 to h = final_wear at constant W and N:
/// with the wear rate r(h) = r0/(1 + H2·h) and ROP R(h) = R0·e^(−a7·h),
///   tb = (hf + H2·hf²/2)/r0,   ΔD = (R0/r0)·∫₀^hf e^(−a7·h)·(1 + H2·h) dh.
template <typename T>
struct BitRun {
  T life;     ///< s
  T footage;  ///< m
  T rop0;     ///< m/s at h = 0
};

/// r0 of the wear model at W/d (klb/in) and N (rpm), per hour, including (1 + H2/2).
template <typename T>
T ToothWearRate(const ToothWearModel& w, const T& wob_per_diameter, const T& rpm) {
  using std::pow;
  return pow(rpm / 60.0, w.h1) * (w.max_wob_per_diameter - 4.0) / (w.max_wob_per_diameter - wob_per_diameter) *
         (1.0 + 0.5 * w.h2) / w.abrasiveness_h;
}

/// ∫₀^hf e^(−a·h)·(1 + H2·h) dh, with the series for small a·hf (no cancellation).
double WearFootageIntegral(double a7, double h2, double hf);

template <typename T>
BitRun<T> BitRunAt(const BourgoyneYoungCoefficients& c, const BourgoyneYoungNormals& n, const ToothWearModel& w,
                   BitConditions<T> x) {
  x.tooth_wear = T(0.0);
  const T rop0 = BourgoyneYoungRop(c, n, x);
  const T w_per_d = x.wob / units::kKiloPoundForce / (x.bit_diameter / units::kInch);
  const T rate = ToothWearRate(w, w_per_d, T(x.rotary_speed / units::kRpm)) / units::kHour;  // 1/s
  const double hf = w.final_wear;
  return {T((hf + 0.5 * w.h2 * hf * hf)) / rate, rop0 / rate * WearFootageIntegral(c.a[6], w.h2, hf), rop0};
}

/// ($/m) of a bit run to final_wear: (Cb + Cr·(tb + tt)) / ΔD.
template <typename T>
T CostPerMetre(const DrillingCosts& k, const BitRun<T>& run) {
  return (k.bit_cost + k.rig_rate * (run.life / units::kHour + k.trip_time_h)) / run.footage;
}

}  // namespace derrick::model
