#pragma once

// Named gain presets of the thesis for the CPID, ADRC and SMC (parameters.md decodes the tables):
// Appendix B (field rig, vertical), Appendix C (field rig, rotational), Table 10.2 (prototype, tuned
// in simulation) and Table 10.3 (prototype, as run on the rig), and the λ, η of 5.1.5.
//
//   const auto hoist = model::MakeHoistPlant<double>(model::FieldRig(), 100);
//   control::Cpid<double> cpid(control::FieldVerticalCpid<double>(), 1e-4, 1e5,
//                              control::VerticalCpidOptions(hoist));
//
// Warning, read before use: the thesis tuned these in Simulink with an actuator it does not specify
// and a 1e-5 s step. derrick's tests find them stable on derrick's field plants only with an ideal
// actuator (HoistPlant/TorsionalPlant with ideal_actuator = true; about 1e4 rad/s behaves alike)
// and short sample times:
//   - vertical CPID (hook-force units): h ≤ 1e-4 s;
//   - vertical ADRC: h < 2/(N·(|D| − 1)) = 6.6e-6 s (initial) and 4.7e-6 s (optimised), the limit
//     of its filtered derivative loop through the cancelled plant (tested at 5e-6 and 2e-6 s);
//   - rotational CPID and ADRC: h ≤ 1e-4 s; rotational SMC: λr·h ≪ 1, h ≤ 1e-5 s.
// With derrick's default field actuator (ωn = 200 rad/s, docs/models.md D16) they limit-cycle at
// the torque limits. See the tests in tests/lib/control/ for the exact conditions checked.

#include "derrick/control/adrc.h"
#include "derrick/control/cpid.h"
#include "derrick/control/smc.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_string.h"

namespace derrick::control {

/// Which column of Appendix B/C: the starting ("current") values or the optimiser's result.
enum class TuningColumn { kInitial, kOptimised };

/// The prototype's tables of chapter 10.
enum class PrototypeTuning {
  kTable10_2Initial,    ///< Table 10.2, current values
  kTable10_2Optimised,  ///< Table 10.2, optimised in Simulink (rise < 0.15 s, settling < 0.3 s, overshoot < 1 %)
  kTable10_3,           ///< Table 10.3, the values that ran on the physical prototype, with anti-windup
};

// ---- CPID (5.1.1) ----------------------------------------------------------------------------

/// Appendix B, CPID. Outer (Po, Io, Do, No) and inner (Pi, Ii, Di, Ni), in hook-force units (the
/// inner PID outputs newtons). Use with VerticalCpidOptions(plant), which converts to motor torque;
/// the inner loop measures the hoisting acceleration (see Cpid).
/// The optimised Io is printed −85473000, the initial −85473222; the bounds are decoded in parameters.md.
template <typename T>
CpidGains<T> FieldVerticalCpid(TuningColumn column = TuningColumn::kOptimised) {
  if (column == TuningColumn::kInitial) {
    return {{T(-667795.0), T(-85473222.0), T(-1074.0), T(2845.0)}, {T(107.0), T(641860.0), T(-0.0014), T(23788.0)}};
  }
  return {{T(-667800.0), T(-85473000.0), T(-1074.0), T(2844.0)}, {T(126.13), T(641800.0), T(-0.0018), T(23788.0)}};
}

/// Appendix C, CPID. The two columns differ only in Do (−10020 → −10021).
template <typename T>
CpidGains<T> FieldRotationalCpid(TuningColumn column = TuningColumn::kOptimised) {
  const T d_outer = column == TuningColumn::kInitial ? T(-10020.0) : T(-10021.0);
  return {{T(1000000.0), T(2944380.0), d_outer, T(23.8)}, {T(1.0), T(1.0), T(0.0), T(100.0)}};
}

/// Tables 10.2 and 10.3, CPID. The optimised Do = −8992 lies outside its printed bounds
/// [−8500, −7500]; it is kept as printed.
template <typename T>
CpidGains<T> PrototypeCpid(PrototypeTuning tuning = PrototypeTuning::kTable10_3) {
  switch (tuning) {
    case PrototypeTuning::kTable10_2Initial:
      return {{T(-10.0), T(-300000.0), T(-8000.0), T(5.0)}, {T(0.02), T(0.25), T(0.3), T(1.0)}};
    case PrototypeTuning::kTable10_2Optimised:
      return {{T(-10.08), T(-300010.0), T(-8992.0), T(4.0)}, {T(0.022), T(0.24), T(0.3), T(1.1)}};
    case PrototypeTuning::kTable10_3:
      break;
  }
  return {{T(-3730.0), T(-30.0), T(-3.0), T(1.0)}, {T(1.0), T(0.5), T(0.01), T(1.0)}};
}

/// CpidOptions for the drawworks: plant sign −1 (5.31), acceleration inner loop, output in the
/// units of the gains (torque_per_output = 1), for a caller that converts the hook force itself.
template <typename T>
CpidOptions<T> VerticalCpidOptions(AntiWindupMode anti_windup = AntiWindupMode::kClamping) {
  CpidOptions<T> o;
  o.inner_loop = CpidInnerLoop::kAcceleration;
  o.plant_sign = -1.0;
  o.anti_windup = anti_windup;
  return o;
}

/// The same with the hook-force units of Appendix B converted to motor torque at hook position x:
/// torque_per_output = r(x)/(n·RG) (3.2), (3.19). The drum radius changes by one cable layer
/// (3.4 %) over a trip; the conversion is fixed at x, as the thesis fixes its plant.
template <typename T>
CpidOptions<T> VerticalCpidOptions(const model::HoistPlant<T>& plant,
                                   AntiWindupMode anti_windup = AntiWindupMode::kClamping, const T& x = T(0.0)) {
  CpidOptions<T> o = VerticalCpidOptions<T>(anti_windup);
  o.torque_per_output = plant.motion().LoadAt(x).drum.radius / (plant.motion().hook().lines * plant.gear_ratio());
  return o;
}

/// CpidOptions for the top drive: plant sign +1 (5.35), acceleration inner loop.
template <typename T>
CpidOptions<T> RotationalCpidOptions(AntiWindupMode anti_windup = AntiWindupMode::kClamping) {
  CpidOptions<T> o;
  o.inner_loop = CpidInnerLoop::kAcceleration;
  o.plant_sign = 1.0;
  o.anti_windup = anti_windup;
  return o;
}

// ---- ADRC (5.1.2) ----------------------------------------------------------------------------

/// Appendix B, ADRC: P, D, N and ω0 (no I). b0 per N·m of motor torque: VerticalInputGain(plant)
/// at the chosen pipe count (the thesis's bv = 1/M, (5.2)).
template <typename T>
AdrcGains<T> FieldVerticalAdrc(const T& b0, TuningColumn column = TuningColumn::kOptimised) {
  if (column == TuningColumn::kInitial) return {{T(-667.0), T(0.0), T(-107.0), T(2844.0)}, T(48.4), b0};
  return {{T(-670.306), T(0.0), T(-150.0), T(2850.4)}, T(155.6), b0};
}

/// Appendix C, ADRC: P, I, D, N, ω0; only the initial column is in the text. The thesis gives no b0.
/// Its gains are torque-scale (P ≈ 7.2e5, like the CPID's Po = 1e6): with b0 = 1/Ir (5.18) they
/// would ask for a 7e5 rad/s loop and limit-cycle at the torque limits. With the default b0 = 1
/// (u0 in N·m) they give a well-behaved loop (tests/lib/control/adrc_test.cc), so that is the preset.
template <typename T>
AdrcGains<T> FieldRotationalAdrc(const T& b0 = T(1.0)) {
  return {{T(716129.5), T(2944388.4), T(-20021.5), T(23.8)}, T(48.0), b0};
}

/// Tables 10.2 and 10.3, ADRC (P, D, N, ω0). b0: VerticalInputGain of the prototype hoist.
template <typename T>
AdrcGains<T> PrototypeAdrc(const T& b0, PrototypeTuning tuning = PrototypeTuning::kTable10_3) {
  switch (tuning) {
    case PrototypeTuning::kTable10_2Initial:
      return {{T(-10.0), T(0.0), T(-8000.0), T(1.5)}, T(19.3), b0};
    case PrototypeTuning::kTable10_2Optimised:
      return {{T(-10.03), T(0.0), T(-8006.0), T(2.5)}, T(19.35), b0};
    case PrototypeTuning::kTable10_3:
      break;
  }
  return {{T(-3730.0), T(0.0), T(-3.0), T(1.0)}, T(40.0), b0};
}

// ---- SMC (5.1.5) -----------------------------------------------------------------------------

/// λ and η of an SMC, with the switching form they were tuned for (see SmcSwitching).
template <typename T>
struct SmcTuning {
  T lambda;
  T eta;
  SmcSwitching switching = SmcSwitching::kReachingCondition;
};

enum class VerticalSmcSource {
  kEquation5_53,         ///< λv = 2220, ηv = 2.5, quoted in (5.53)
  kAppendixBInitial,     ///< λ = 2500, η = 2.5
  kAppendixBOptimised,   ///< λ = 3000, η = 2.4998
};

/// Field vertical SMC. η > 0 is taken as the reaching rate (m/s²) of kReachingCondition.
template <typename T>
SmcTuning<T> FieldVerticalSmc(VerticalSmcSource source = VerticalSmcSource::kEquation5_53) {
  switch (source) {
    case VerticalSmcSource::kAppendixBInitial:
      return {T(2500.0), T(2.5)};
    case VerticalSmcSource::kAppendixBOptimised:
      return {T(3000.0), T(2.4998)};
    case VerticalSmcSource::kEquation5_53:
      break;
  }
  return {T(2220.0), T(2.5)};
}

/// Field rotational SMC, (5.65): λr = 30000, ηr = 2.5 (rad/s²). λr·h must stay well below 1, so
/// sample at h ≤ 1e-5 s.
template <typename T>
SmcTuning<T> FieldRotationalSmc() {
  return {T(30000.0), T(2.5)};
}

/// Prototype SMC, Tables 10.2 and 10.3. The printed η is negative: with the printed switching term
/// (5.52), whose sign is wrong for the hoist's negative input gain, a negative η is what makes s
/// converge. So these presets use SmcSwitching::kAsPrinted, where η is in the units of u (newtons
/// at the hook), and keep the printed values.
template <typename T>
SmcTuning<T> PrototypeSmc(PrototypeTuning tuning = PrototypeTuning::kTable10_3) {
  switch (tuning) {
    case PrototypeTuning::kTable10_2Initial:
      return {T(25.0), T(-10.0), SmcSwitching::kAsPrinted};
    case PrototypeTuning::kTable10_2Optimised:
      return {T(28.36), T(-10.8), SmcSwitching::kAsPrinted};
    case PrototypeTuning::kTable10_3:
      break;
  }
  return {T(28.36), T(-10.08), SmcSwitching::kAsPrinted};
}

/// SmcParams for the hoist of `plant` at hook position x: J = M(x), σ = −1, torque_per_input =
/// r(x)/(n·RG), and the given tuning, uncertainty (VerticalSmcUncertainty) and boundary layer Φ.
template <typename T>
SmcParams<T> VerticalSmcParams(const model::HoistPlant<T>& plant, const SmcTuning<T>& tuning,
                               const SmcUncertainty<T>& uncertainty, const T& boundary_layer = T(0.0),
                               const T& x = T(0.0)) {
  const model::HookLoad<T> load = plant.motion().LoadAt(x);
  SmcParams<T> p;
  p.lambda = tuning.lambda;
  p.eta = tuning.eta;
  p.switching = tuning.switching;
  p.inertia = load.equivalent_mass;
  p.plant_sign = -1.0;
  p.torque_per_input = load.drum.radius / (plant.motion().hook().lines * plant.gear_ratio());
  p.boundary_layer = boundary_layer;
  p.uncertainty = uncertainty;
  return p;
}

/// SmcParams for the top drive of `string`: J = Ir, σ = +1, torque_per_input = 1.
template <typename T>
SmcParams<T> RotationalSmcParams(const model::TorsionalString<T>& string, const SmcTuning<T>& tuning,
                                 const SmcUncertainty<T>& uncertainty, const T& boundary_layer = T(0.0)) {
  SmcParams<T> p;
  p.lambda = tuning.lambda;
  p.eta = tuning.eta;
  p.switching = tuning.switching;
  p.inertia = string.params().ir;
  p.plant_sign = 1.0;
  p.torque_per_input = T(1.0);
  p.boundary_layer = boundary_layer;
  p.uncertainty = uncertainty;
  return p;
}

/// An SmcUncertainty<double> in another scalar (the ranges are data; tuning differentiates λ, η).
template <typename T>
SmcUncertainty<T> CastUncertainty(const SmcUncertainty<double>& u) {
  return {T(u.rate_coefficient), T(u.position_coefficient), T(u.rate_bound),
          T(u.position_bound),   T(u.disturbance),          T(u.disturbance_bound)};
}

}  // namespace derrick::control
