#pragma once

#include <string>

#include "derrick/control/loop_input.h"
#include "derrick/input_error.h"
#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// The model knowledge of a sliding mode controller, 5.1.5: the estimate f̂ of the unknown
/// dynamics f of ẍ = f + (σ/J)·u and the bound F ≥ |f − f̂|,
///
///   f̂ = −(ā·ẋ + b̄·x) + d̂,    F = Δa·|ẋ| + Δb·|x| + Δd,
///
/// where (ā, Δa) are the midpoint and half-width of the range of a, likewise b, so that every a in
/// the range satisfies |a − ā| ≤ Δa. The vertical motion (5.42) has a = α = Kf/M and b = 0; the
/// rotational (5.55) a = C/Ir and b = K/Ir. Build them with VerticalSmcUncertainty and
/// RotationalSmcUncertainty from the parameter ranges, so they follow the model.
///
/// d̂ and Δd are a derrick extension (0 in the thesis): the weight term duv = (Ws − W + Dv)/M of
/// (5.42) is about 6.2 m/s² at 100 pipes, more than ηv = 2.5, and (5.45)–(5.47) leave it out, so with
/// d̂ = 0 the reaching condition does not hold and the loop keeps a speed error of about
/// (duv − η)/λ. Setting d̂ to the known static part (e.g. Ws/M from the hook load) restores it.
template <typename T>
struct SmcUncertainty {
  T rate_coefficient = T(0.0);      ///< ā, 1/s
  T position_coefficient = T(0.0);  ///< b̄, 1/s²
  T rate_bound = T(0.0);            ///< Δa, 1/s
  T position_bound = T(0.0);        ///< Δb, 1/s²
  T disturbance = T(0.0);           ///< d̂, m/s² or rad/s²
  T disturbance_bound = T(0.0);     ///< Δd, m/s² or rad/s²
};

/// A closed interval [lower, upper] of a model parameter over the operating range (pipe count).
struct ParameterRange {
  double lower;
  double upper;
  double Midpoint() const { return 0.5 * (lower + upper); }
  double HalfWidth() const { return 0.5 * (upper - lower); }
};

/// (5.44)–(5.47) from the range of α: ā = (α1 + α2)/2, Δa = (α2 − α1)/2. Throws InputError for an
/// empty or negative range. The thesis's α ∈ [5.0852e-5, 2.144e-4] gives 1.3263e-4 and 8.178e-5.
SmcUncertainty<double> VerticalSmcUncertaintyFromAlpha(const ParameterRange& alpha);

/// (5.43)–(5.44): α = Kf/M, so α1 = Kf/M_max and α2 = Kf/M_min; then (5.45)–(5.47).
SmcUncertainty<double> VerticalSmcUncertainty(const ParameterRange& equivalent_mass, double mud_friction);

/// (5.56)–(5.59) from the ranges of a and b: ā = (a1 + a2)/2, Δa = (a2 − a1)/2, likewise b.
/// The thesis's ranges give 256.8526, 0.0019 (f̂) and 237.6161, 0.0016 (F).
SmcUncertainty<double> RotationalSmcUncertainty(const ParameterRange& a, const ParameterRange& b);

/// How the ranges of a = C/Ir and b = K/Ir follow from the ranges of Ir and C.
enum class RangePairing {
  /// As the thesis pairs them for (5.56): a1 = C_min/Ir_min, a2 = C_max/Ir_max, b1 = K/Ir_max,
  /// b2 = K/Ir_min. Not a bound on C/Ir: no pipe count realises these pairs (docs/models.md D20).
  kThesis,
  /// Interval arithmetic: a ∈ [C_min/Ir_max, C_max/Ir_min], b ∈ [K/Ir_max, K/Ir_min]; a true bound.
  kInterval,
};

struct RotationalSmcRanges {
  ParameterRange a;
  ParameterRange b;
};

/// a and b ranges of (5.55)–(5.56) from the top-drive inertia range, the damping range and the
/// stiffness K (the thesis's assignment: C = G·JP/(NP·LP), K = 0.473).
RotationalSmcRanges RotationalRangesFrom(const ParameterRange& inertia, const ParameterRange& damping,
                                         double stiffness, RangePairing pairing);

/// (5.43) from the model: the equivalent mass M = mH + n²/r²·Id (3.18) at hook position x over
/// pipes_min … pipes_max. M grows with the pipe count, so the ends are the extremes.
ParameterRange EquivalentMassRange(const model::RigParams& rig, double pipes_min, double pipes_max, double x = 0.0);

/// (5.56) from the model: Ir and C of the 2-lump string (3.53)–(3.54) (thirds split) in the given
/// convention over pipes_min … pipes_max, paired as `pairing` says.
RotationalSmcRanges RotationalRangesFromRig(const model::RigParams& rig, double pipes_min, double pipes_max,
                                            model::StringConvention convention, RangePairing pairing);

/// How the switching term enters the control law.
enum class SmcSwitching {
  /// u = σ·J·(−f̂ + ẍref − λ·ė − K·sw(s)), K = F + η in the units of ẍ. Then ṡ = f − f̂ − K·sw(s),
  /// and with |f − f̂| ≤ F: ½·d(s²)/dt ≤ −η·|s| outside the boundary layer, so |s| reaches the layer
  /// within (|s(0)| − Φ)/η. The default.
  kReachingCondition,
  /// (5.52) and (5.64) as printed: u = σ·J·(−f̂ + ẍref − λ·ė) − K·sw(s), with K added in the units
  /// of u. For the rotational loop (σ = +1) this has the right sign but K is not scaled by Ir; for the
  /// vertical loop (σ = −1), where u enters as −u/M (5.42), it has the wrong sign: it drives s away
  /// from 0 at the rate K/M. The prototype's optimised η = −10.8 (Table 10.2) is that sign flip found
  /// by the optimiser. For reproducing the thesis only.
  kAsPrinted,
};

/// Parameters of Smc. Everything T, so λ, η and the model can be tuned.
template <typename T>
struct SmcParams {
  T lambda = T(1.0);  ///< λ of (5.49), (5.61), 1/s, > 0
  T eta = T(1.0);     ///< η of (5.53), (5.65), the reaching rate, m/s² or rad/s², > 0 for kReachingCondition
  /// J: M (kg, vertical, (5.51)) or Ir (kg·m², rotational, (5.63)), the nominal input scaling.
  T inertia = T(1.0);
  /// σ: −1 when u enters as −u/M (5.42), the hoist force that lifts; +1 when +u/Ir (5.55).
  double plant_sign = 1.0;
  /// Motor torque per unit of u. The vertical u is the hook force (n/r)·τD = (n/r)·RG·τM (3.2),
  /// (3.19), so τM = u·r/(n·RG): pass r/(n·RG) (SmcTorquePerHookForce). 1 for the top drive.
  T torque_per_input = T(1.0);
  /// Φ: 0 for sgn(s) exactly as (5.52); > 0 for sat(s/Φ), a boundary layer against chattering.
  T boundary_layer = T(0.0);
  SmcSwitching switching = SmcSwitching::kReachingCondition;
  SmcUncertainty<T> uncertainty;
};

/// r/(n·RG) of the hoist at the drum radius r: the motor torque that makes one newton at the hook.
inline double SmcTorquePerHookForce(double drum_radius, double lines, double gear_ratio) {
  return drum_radius / (lines * gear_ratio);
}

/// 5.1.5 sliding mode controller (5.41)–(5.65) on a speed loop, Fig. 5.10.
///
/// The thesis's SMC works on the position error e = x − xref (5.48), (5.60), while the loop measures
/// the speed y = ẋ. So the controller keeps x = ∫y dt and e = ∫(y − r) dt itself (trapezoidal rule,
/// from 0 at Reset), and ė = y − r. With ẍref = ṙ from LoopInput::reference_rate:
///
///   s = ė + λ·e                                                     (5.49), (5.61)
///   u = σ·J·(−f̂ + ẍref − λ·ė − K·sw(s)),   K = F + η,               (5.51)–(5.53), (5.63)–(5.65)
///   τM = sat(torque_per_input·u),  |τM| ≤ u_max,
///
/// sw(s) = sgn(s), or sat(s/Φ) with a boundary layer. For σ = −1 (vertical) u is the first line of
/// (5.52), M·(f̂ − ẍref + λ·ė), plus M·K·sw(s); for σ = +1 it is (5.64) with the switching term
/// Ir·K·sw(s). The printed (5.52)/(5.64) add K·sgn(s) unscaled and, for the vertical form, with the
/// wrong sign (see SmcSwitching); kAsPrinted reproduces them.
///
/// Assumptions behind the reaching time ≤ (|s(0)| − Φ)/η: J is the true inertia, |f − f̂| ≤ F
/// holds, the torque does not saturate, and the actuator is fast compared with 1/λ. The sampled
/// switching term chatters at the sample rate with sgn(s); use Φ > 0 with a real actuator.
/// Warning: x = ∫y grows without bound for a rotating string, and with b̄, Δb ≠ 0 (the rotational
/// model (5.57)) so do f̂ and F; the thesis's b is tiny (0.0019), but runs of minutes feel it.
/// Update() is allocation-free.
template <typename T>
class Smc final {
 public:
  /// Throws InputError for h ≤ 0, u_max ≤ 0, λ ≤ 0, J ≤ 0, Φ < 0, a zero plant sign, or η ≤ 0 with
  /// kReachingCondition.
  Smc(const SmcParams<T>& p, double sample_time, const T& torque_limit)
      : p_(p), h_(sample_time), u_max_(torque_limit) {
    if (!(sample_time > 0.0)) throw InputError("SMC: sample time must be > 0");
    if (!(ValueOf(torque_limit) > 0.0)) throw InputError("SMC: torque limit must be > 0");
    if (!(ValueOf(p.lambda) > 0.0)) throw InputError("SMC: lambda must be > 0 (5.49)");
    if (!(ValueOf(p.inertia) > 0.0)) throw InputError("SMC: inertia (M or Ir) must be > 0");
    if (ValueOf(p.boundary_layer) < 0.0) throw InputError("SMC: boundary layer must be >= 0");
    if (p.plant_sign == 0.0) throw InputError("SMC: plant_sign must be +1 or -1");
    if (p.switching == SmcSwitching::kReachingCondition && !(ValueOf(p.eta) > 0.0)) {
      throw InputError("SMC: eta must be > 0 (the reaching condition needs a strictly positive rate)");
    }
    sigma_ = p.plant_sign > 0.0 ? 1.0 : -1.0;
  }

  /// One sample: returns the motor torque command, |τM| ≤ u_max.
  T Update(const LoopInput<T>& in) {
    const T e_dot = in.measurement - in.reference;
    if (!primed_) {
      primed_ = true;
    } else {
      // Trapezoidal ∫: the speed between samples is not known, the mean of its ends is the best guess.
      const T half_h(0.5 * h_);
      position_error_ += half_h * (e_dot + last_error_rate_);
      position_ += half_h * (in.measurement + last_measurement_);
    }
    last_error_rate_ = e_dot;
    last_measurement_ = in.measurement;

    const SmcUncertainty<T>& m = p_.uncertainty;
    const T& y = in.measurement;
    const T f_hat = -(m.rate_coefficient * y + m.position_coefficient * position_) + m.disturbance;
    const T bound = m.rate_bound * Abs(y) + m.position_bound * Abs(position_) + m.disturbance_bound;
    gain_ = bound + p_.eta;
    surface_ = e_dot + p_.lambda * position_error_;
    const T sw = ValueOf(p_.boundary_layer) > 0.0 ? Clamp(T(surface_ / p_.boundary_layer), T(-1.0), T(1.0))
                                                   : Sign(surface_);
    const T sj = T(sigma_) * p_.inertia;
    const T equivalent = -f_hat + in.reference_rate - p_.lambda * e_dot;
    T u;
    if (p_.switching == SmcSwitching::kReachingCondition) {
      u = sj * (equivalent - gain_ * sw);
    } else {
      u = sj * equivalent - gain_ * sw;
    }
    input_ = u;
    return Clamp(T(p_.torque_per_input * u), T(-u_max_), u_max_);
  }

  /// Back to e = x = 0; the next sample starts the integrals.
  void Reset() {
    position_error_ = T(0.0);
    position_ = T(0.0);
    last_error_rate_ = T(0.0);
    last_measurement_ = T(0.0);
    surface_ = T(0.0);
    gain_ = T(0.0);
    input_ = T(0.0);
    primed_ = false;
  }

  /// s, e = x − xref, x and K = F + η of the last sample, and u before the torque conversion.
  const T& surface() const { return surface_; }
  const T& position_error() const { return position_error_; }
  const T& position() const { return position_; }
  const T& switching_gain() const { return gain_; }
  const T& input() const { return input_; }
  const SmcParams<T>& params() const { return p_; }
  double sample_time() const { return h_; }

 private:
  SmcParams<T> p_;
  double h_;
  T u_max_;
  double sigma_ = 1.0;
  T position_error_ = T(0.0);
  T position_ = T(0.0);
  T last_error_rate_ = T(0.0);
  T last_measurement_ = T(0.0);
  T surface_ = T(0.0);
  T gain_ = T(0.0);
  T input_ = T(0.0);
  bool primed_ = false;
};

static_assert(LoopController<Smc<double>, double>, "Smc implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/smc.cc.
extern template class Smc<double>;

}  // namespace derrick::control
