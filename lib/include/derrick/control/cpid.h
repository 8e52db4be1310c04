#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "derrick/control/loop_input.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// Gains of one parallel-form PID with a first-order derivative filter, the Simulink PID block form
/// that the thesis tunes (Appendices B and C: P, I, D, N):
///
///   C(s) = P + I/s + D·N·s/(s + N).
///
/// The gains are T so that tuning can differentiate through them. They may be negative: the vertical
/// loop has a negative plant gain (5.31), and the thesis's optimiser returns mixed signs.
template <typename T>
struct PidGains {
  T p = T(0.0);    ///< proportional, output units per error unit
  T i = T(0.0);    ///< integral, output units per error unit per second
  T d = T(0.0);    ///< derivative, output units per error unit times seconds
  T n = T(100.0);  ///< derivative filter bandwidth N, rad/s (> 0 whenever d ≠ 0)
};

/// How a PID keeps its integrator from winding up while its output is saturated, 10.4.4.1.
enum class AntiWindupMode {
  kNone,             ///< the integrator integrates I·e regardless of saturation (for comparison only)
  kBackCalculation,  ///< ẋI = I·e + Kt·(sat(u) − u): the saturation excess discharges the integrator
  kClamping,         ///< conditional integration: the integrator stops while the output is saturated
                     ///< and I·e would push it further into the limit
};

/// Anti-windup selection. For back-calculation the tracking gain Kt defaults to the thesis's rule
/// (10.4.4.1), see DefaultTrackingGain().
template <typename T>
struct AntiWindup {
  AntiWindupMode mode = AntiWindupMode::kClamping;
  std::optional<T> tracking_gain;  ///< Kt, 1/s; unset = DefaultTrackingGain(gains)
};

/// 10.4.4.1: "a reasonable value [of the back-calculation gain Kt] can be 1/Ti for PI, and
/// 1/√(Ti·Td) for PID controllers", with Ti = P/I and Td = D/P, so Ti·Td = D/I.
///
/// Kt = 1/√(D/I) when D/I > 0; otherwise (D = 0, or a D of the opposite sign to I, as the thesis's
/// inner vertical loop has with Di < 0 < Ii) the PI rule Kt = |I/P| = 1/|Ti|; 0 when I = 0, since
/// there is then no integrator to discharge, and |I| when P = 0 = D (a pure integrator, Ti := 1 s).
template <typename T>
T DefaultTrackingGain(const PidGains<T>& g) {
  using std::sqrt;
  if (ValueOf(g.i) == 0.0) return T(0.0);
  const T ti_td = g.d / g.i;
  if (ValueOf(ti_td) > 0.0) return T(1.0) / sqrt(ti_td);
  if (ValueOf(g.p) != 0.0) return Abs(T(g.i / g.p));
  return Abs(g.i);
}

/// A discrete PID updated once per sample period h, its output clamped to [−limit, limit]. It is
/// the building block of the CPID's two loops and of the ADRC's PD.
///
/// Discretisation (stated, since tuned gains depend on it):
/// - integral: forward Euler, xI[k+1] = xI[k] + h·I·e[k] (the Simulink discrete PID default), with
///   the integrator state xI kept in output units (Initialize sets it from an output directly);
/// - derivative: backward Euler of D·N·s/(s + N), d[k] = (d[k−1] + D·N·(e[k] − e[k−1]))/(1 + N·h).
///   Backward Euler is stable for every N·h. The thesis's filters are fast (Ni = 23788 rad/s, so
///   N·h = 24 at h = 1 ms), where Tustin's pole (1 − N·h/2)/(1 + N·h/2) → −1 would ring.
/// - back-calculation: xI[k+1] = xI[k] + h·I·e + γ·(sat(u) − u) with γ = h·Kt/(1 + h·Kt), i.e. the
///   tracking term ẋI = Kt·(sat(u) − u) by backward Euler (while saturated, u is affine in xI), the
///   integral by forward Euler. Unconditionally stable, exactly the plain integrator while
///   unsaturated, and for h·Kt → ∞ it puts the output back on the limit in one sample. (Forward
///   Euler of the tracking term, γ = h·Kt, diverges for h·Kt > 2; the thesis's inner loop has
///   Kt ≈ 6000/s, so h·Kt = 6 at h = 1 ms.)
/// - clamping: xI freezes while u is outside the limits and I·e has the sign of the excess.
///
/// The first sample after construction or Reset() takes e[−1] = e[0], so there is no derivative
/// kick at start-up. Update() is allocation-free; the class is a value type (copy it to branch).
///
/// Bumpless transfer: Initialize(e, u) sets the state so that the next Update(e) returns u (within
/// the limits), e.g. when switching from manual to automatic or from another controller.
template <typename T>
class FilteredPid final {
 public:
  /// Throws InputError for h ≤ 0, limit ≤ 0 or N ≤ 0 with D ≠ 0.
  FilteredPid(const PidGains<T>& gains, double sample_time, const T& limit, const AntiWindup<T>& anti_windup = {})
      : g_(gains), h_(sample_time), limit_(limit), mode_(anti_windup.mode) {
    if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
      throw InputError("FilteredPid: sample time must be > 0, got " + std::to_string(sample_time));
    }
    if (!(ValueOf(limit) > 0.0)) throw InputError("FilteredPid: output limit must be > 0");
    if (ValueOf(g_.d) != 0.0 && !(ValueOf(g_.n) > 0.0)) {
      throw InputError("FilteredPid: derivative filter N must be > 0 when D is nonzero");
    }
    kt_ = anti_windup.tracking_gain ? *anti_windup.tracking_gain : DefaultTrackingGain(g_);
    if (ValueOf(kt_) < 0.0) throw InputError("FilteredPid: back-calculation gain Kt must be >= 0");
    // D·N/(1 + N·h) and 1/(1 + N·h) of the backward-Euler derivative filter, computed once.
    const T one_plus_nh = T(1.0) + g_.n * T(h_);
    d_gain_ = g_.d * g_.n / one_plus_nh;
    d_pole_ = T(1.0) / one_plus_nh;
  }

  /// One sample with the error e (derivative on the error, as the thesis's Simulink PID).
  /// Returns the saturated output.
  T Update(const T& error) { return Update(error, error); }

  /// One sample where the derivative acts on `derivative_input` instead of the error, e.g. −y for
  /// derivative on the measurement (no derivative kick on reference steps).
  T Update(const T& error, const T& derivative_input) { return Update(error, derivative_input, 0); }

  /// The same, where a downstream stage reports that it is saturated: downstream_saturation = +1
  /// (or −1) when an increase (decrease) of this stage's output cannot act because the stage it
  /// feeds is at its limit. The integrator then also stops integrating in that direction (in either
  /// anti-windup mode, not in kNone). This is how the outer loop of a cascade does not wind up while
  /// the inner loop saturates.
  T Update(const T& error, const T& derivative_input, int downstream_saturation) {
    if (!primed_) {
      last_derivative_input_ = derivative_input;
      primed_ = true;
    }
    derivative_ = d_pole_ * derivative_ + d_gain_ * (derivative_input - last_derivative_input_);
    last_derivative_input_ = derivative_input;
    const T p_plus_d = g_.p * error + derivative_;
    unsaturated_ = p_plus_d + integral_;
    const T output = Clamp(unsaturated_, T(-limit_), limit_);
    const T h(h_);
    switch (mode_) {
      case AntiWindupMode::kNone:
        integral_ += h * g_.i * error;
        break;
      case AntiWindupMode::kBackCalculation:
        if (Pushes(error, downstream_saturation)) break;
        integral_ += h * g_.i * error + h * kt_ / (T(1.0) + h * kt_) * (output - unsaturated_);
        break;
      case AntiWindupMode::kClamping: {
        const double push = ValueOf(g_.i) * ValueOf(error);
        const double u = ValueOf(unsaturated_), lim = ValueOf(limit_);
        const bool saturating = (u > lim && push > 0.0) || (u < -lim && push < 0.0);
        if (!saturating && !Pushes(error, downstream_saturation)) integral_ += h * g_.i * error;
        break;
      }
    }
    return output;
  }

  /// Back to the state after construction: zero integrator and filter, next sample unprimed.
  void Reset() {
    integral_ = T(0.0);
    derivative_ = T(0.0);
    unsaturated_ = T(0.0);
    last_derivative_input_ = T(0.0);
    primed_ = false;
  }

  /// Bumpless transfer: set the state so that Update(error) (with derivative_input = error) returns
  /// `output` clamped to the limits. The derivative filter is discharged and primed with `error`,
  /// and the integrator takes up the rest: xI = output − P·e.
  void Initialize(const T& error, const T& output) { Initialize(error, error, output); }
  void Initialize(const T& error, const T& derivative_input, const T& output) {
    derivative_ = T(0.0);
    last_derivative_input_ = derivative_input;
    primed_ = true;
    const T target = Clamp(output, T(-limit_), limit_);
    integral_ = target - g_.p * error;
    unsaturated_ = target;
  }

  const PidGains<T>& gains() const { return g_; }
  double sample_time() const { return h_; }
  const T& limit() const { return limit_; }
  AntiWindupMode anti_windup_mode() const { return mode_; }
  const T& tracking_gain() const { return kt_; }
  /// Integrator state xI, in output units.
  const T& integral() const { return integral_; }
  /// Filtered derivative term d[k] of the last sample, in output units.
  const T& derivative_term() const { return derivative_; }
  /// P·e + xI + d of the last sample, before the clamp.
  const T& unsaturated_output() const { return unsaturated_; }

 private:
  // True when I·e drives the output further in the direction in which the downstream stage is stuck.
  bool Pushes(const T& error, int downstream_saturation) const {
    return downstream_saturation != 0 && ValueOf(g_.i) * ValueOf(error) * downstream_saturation > 0.0;
  }

  PidGains<T> g_;
  double h_;
  T limit_;
  AntiWindupMode mode_;
  T kt_;
  T d_gain_, d_pole_;
  T integral_ = T(0.0);
  T derivative_ = T(0.0);
  T unsaturated_ = T(0.0);
  T last_derivative_input_ = T(0.0);
  bool primed_ = false;
};

/// What the inner loop of the cascade measures.
enum class CpidInnerLoop {
  /// The rate of the measured speed, (y[k] − y[k−1])/h, times the plant's gain sign, so that a
  /// positive torque raises it (for the drawworks: the hoisting acceleration −v̇). The outer PID sets
  /// an acceleration set-point in m/s² (rad/s²). This is the thesis's reading (5.1.1): the inner PID
  /// "rejects disturbance, which is a kind of vertical or rotational acceleration, locally". It is the
  /// default, and the reading under which the Appendix B gains give a stable loop (see Cpid).
  kAcceleration,
  /// The measured motor torque LoopInput::actuator_torque; the outer PID sets a torque set-point in
  /// N·m, the classic drive cascade (speed loop over a torque loop). Needs an actuator with lag
  /// between command and measured torque: with an instantaneous actuator the sampled loop has its
  /// pole at z = −Pi, so it is stable only for |Pi| < 1.
  kActuatorTorque,
};

/// Gains of the cascade, outer (speed error → inner set-point) and inner (inner error → torque).
template <typename T>
struct CpidGains {
  PidGains<T> outer;
  PidGains<T> inner;
};

template <typename T>
struct CpidOptions {
  CpidInnerLoop inner_loop = CpidInnerLoop::kAcceleration;
  /// Sign of the plant gain from motor torque to speed: −1 for the drawworks (GPv = −1/(Ms + Kf),
  /// (5.31)), +1 for the top drive (5.35). Used only by kAcceleration.
  double plant_sign = 1.0;
  /// |inner set-point| ≤ setpoint_limit (m/s² or N·m): the outer PID's output limit. Unlimited by
  /// default; its anti-windup then acts only through the inner loop's saturation.
  T setpoint_limit = T(std::numeric_limits<double>::infinity());
  AntiWindupMode anti_windup = AntiWindupMode::kClamping;
  std::optional<T> outer_tracking_gain;  ///< Kt of the outer PID; unset = DefaultTrackingGain
  std::optional<T> inner_tracking_gain;  ///< Kt of the inner PID; unset = DefaultTrackingGain
  /// Motor torque per unit of the inner PID's output. 1 when the gains produce N·m (Appendix C, the
  /// top drive). The thesis's vertical loop acts on the hook force uv = (n/r)·τD of (5.30)–(5.31),
  /// (5.41), so Appendix B's gains produce newtons: pass r/(n·RG) (VerticalCpidOptions(plant) does).
  /// The torque limit, LoopInput::actuator_torque and Initialize's output stay in N·m; Cpid converts.
  T torque_per_output = T(1.0);
};

/// 5.1.1 cascade PID (CPID), Fig. 5.3: the outer PID on the speed error e = r − y sets the set-point
/// of an inner PID, which must be much faster, and whose output is the motor torque command.
///
///   w = Co(s)·(r − y),   u = sat(Ci(s)·(w − m)),   C(s) = P + I/s + D·N·s/(s + N),
///
/// with m the inner measurement (CpidInnerLoop) and |u| ≤ u_max, each PID a FilteredPid (forward
/// Euler integral, backward-Euler derivative filter). Anti-windup (10.4.4.1) acts in both loops:
/// the inner by its own saturation; the outer by its set-point limit and, since the outer cannot see
/// the torque limit, also by freezing its integrator while the inner loop is saturated in the
/// direction it pushes (so the outer integral does not wind up behind a saturated inner loop).
///
/// Units: the inner PID's output is in the units of its gains, times CpidOptions::torque_per_output
/// to give the motor torque. Appendix B's vertical gains are in newtons at the hook (uv of (5.31),
/// (5.41)), Appendix C's in N·m.
///
/// Which inner measurement the thesis's gains imply: Appendix B has a negative outer loop
/// (Po = −667795, the negative plant) and a positive inner loop (Pi = 107, Ii = 641860). A positive
/// inner loop needs an inner variable that a positive torque raises; with Pi = 107 on a unit-gain
/// torque (or force) measurement, the sampled inner loop is unstable (pole at z ≈ −Pi). Measured
/// as the hoisting acceleration −v̇ (m/s²), in hook-force units, the cascade follows a shaped 0.1 m/s
/// step on the field hoist (100 and 300 pipes) without overshoot, settled to 2 % in 0.06 s, with an
/// ideal actuator at h = 1e-4 s (tests/lib/control/cpid_test.cc). The same gains read as N·m
/// (torque_per_output = 1, 103 times stiffer) also work, but only for h ≤ 1e-5 s.
/// Warning: the loop is stiff. With the hook-force units it needs h ≤ 1e-4 s and an actuator of
/// about 1e4 rad/s or faster; it limit-cycles at the torque limits with derrick's default field
/// actuator (ωn = 200 rad/s, docs/models.md D16) and at h = 1e-3 s.
///
/// Update() is allocation-free. Bumpless transfer: Initialize(in, u) before the first Update after
/// a switch (manual → automatic, or from another controller) makes that Update return u.
template <typename T>
class Cpid final {
 public:
  /// Throws InputError for h ≤ 0, u_max ≤ 0, torque_per_output ≤ 0, a zero plant sign, or a PID
  /// with D ≠ 0 and N ≤ 0.
  Cpid(const CpidGains<T>& gains, double sample_time, const T& torque_limit, const CpidOptions<T>& options = {})
      : options_(CheckedOptions(options)),
        h_(sample_time),
        outer_(gains.outer, sample_time, options.setpoint_limit,
               AntiWindup<T>{options.anti_windup, options.outer_tracking_gain}),
        inner_(gains.inner, sample_time, T(torque_limit / options.torque_per_output),
               AntiWindup<T>{options.anti_windup, options.inner_tracking_gain}) {}

  /// One sample: returns the motor torque command, |u| ≤ u_max.
  T Update(const LoopInput<T>& in) {
    const T m = InnerMeasurement(in);
    // The inner loop's saturation in the previous sample tells the outer integrator which way it
    // must not integrate; ∂u/∂w has the sign of the inner gain.
    setpoint_ = outer_.Update(in.reference - in.measurement, in.reference - in.measurement, inner_saturation_);
    const T u = inner_.Update(setpoint_ - m);
    const double excess = ValueOf(inner_.unsaturated_output()) - ValueOf(u);
    const double inner_sign = InnerGainSign();
    inner_saturation_ = excess == 0.0 ? 0 : ((excess > 0.0) == (inner_sign > 0.0) ? 1 : -1);
    inner_measurement_ = m;
    return options_.torque_per_output * u;
  }

  /// Back to the initial state.
  void Reset() {
    outer_.Reset();
    inner_.Reset();
    primed_ = false;
    inner_saturation_ = 0;
    setpoint_ = T(0.0);
    inner_measurement_ = T(0.0);
    last_measurement_ = T(0.0);
  }

  /// Bumpless transfer: the next Update(in) returns `current_output` (clamped to ±u_max), assuming
  /// the loop is quasi-static at the switch (zero acceleration; for kActuatorTorque the inner
  /// set-point starts at the measured torque).
  void Initialize(const LoopInput<T>& in, const T& current_output) {
    last_measurement_ = in.measurement;
    primed_ = true;
    const T m = options_.inner_loop == CpidInnerLoop::kAcceleration ? T(0.0)
                                                                     : T(in.actuator_torque / options_.torque_per_output);
    const T e = in.reference - in.measurement;
    outer_.Initialize(e, m);
    inner_.Initialize(T(0.0), T(current_output / options_.torque_per_output));
    inner_saturation_ = 0;
    setpoint_ = m;
    inner_measurement_ = m;
  }

  const FilteredPid<T>& outer() const { return outer_; }
  const FilteredPid<T>& inner() const { return inner_; }
  const CpidOptions<T>& options() const { return options_; }
  double sample_time() const { return h_; }
  /// The inner set-point w and the inner measurement m of the last sample.
  const T& inner_setpoint() const { return setpoint_; }
  const T& inner_measurement() const { return inner_measurement_; }

 private:
  static const CpidOptions<T>& CheckedOptions(const CpidOptions<T>& o) {
    if (o.plant_sign == 0.0) throw InputError("Cpid: plant_sign must be +1 or -1");
    if (!(ValueOf(o.torque_per_output) > 0.0)) throw InputError("Cpid: torque_per_output must be > 0");
    return o;
  }

  T InnerMeasurement(const LoopInput<T>& in) {
    if (options_.inner_loop == CpidInnerLoop::kActuatorTorque) return in.actuator_torque / options_.torque_per_output;
    if (!primed_) {
      last_measurement_ = in.measurement;
      primed_ = true;
    }
    const T rate = (in.measurement - last_measurement_) / T(h_);
    last_measurement_ = in.measurement;
    return T(options_.plant_sign > 0.0 ? rate : T(-rate));
  }

  double InnerGainSign() const {
    const double p = ValueOf(inner_.gains().p), i = ValueOf(inner_.gains().i);
    return p != 0.0 ? (p > 0.0 ? 1.0 : -1.0) : (i >= 0.0 ? 1.0 : -1.0);
  }

  CpidOptions<T> options_;
  double h_;
  FilteredPid<T> outer_;
  FilteredPid<T> inner_;
  T setpoint_ = T(0.0);
  T inner_measurement_ = T(0.0);
  T last_measurement_ = T(0.0);
  bool primed_ = false;
  int inner_saturation_ = 0;
};

static_assert(LoopController<Cpid<double>, double>, "Cpid implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/cpid.cc.
extern template class Cpid<double>;

}  // namespace derrick::control
