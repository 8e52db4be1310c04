#pragma once

#include <limits>
#include <string>

#include "derrick/control/cpid.h"
#include "derrick/control/extended_state_observer.h"
#include "derrick/control/loop_input.h"
#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_string.h"
#include "derrick/scalar.h"

namespace derrick::control {

/// Gains of the ADRC, Appendices B and C: the PD (PID for the rotational loop of Appendix C) on
/// the speed error with derivative filter N, the observer bandwidth ω0, and the input gain b0.
template <typename T>
struct AdrcGains {
  PidGains<T> pd;       ///< P, (I,) D, N. Signs as the thesis's: they carry the plant's sign.
  T omega0 = T(50.0);   ///< ESO bandwidth ω0, rad/s
  T b0 = T(1.0);        ///< signed input gain, ẏ = f + b0·u per N·m of the command (see below)
};

/// What the PD acts on.
enum class AdrcFeedback {
  kMeasurement,        ///< e = r − y, the thesis's "PD on the speed error" (Fig. 5.4); default
  kObserverEstimate,   ///< e = r − ẑ1, the usual linear ADRC form (the observer filters the noise)
};

/// Which input the ESO is told the plant received over the last interval.
enum class EsoInput {
  kClampedCommand,  ///< the previous command clamped to ±u_max (exact for an ideal actuator); default
  kActuatorTorque,  ///< LoopInput::actuator_torque, the measured motor torque (includes actuator lag)
  /// The previous command before the clamp. Wrong on purpose: the extended state then winds up
  /// while the actuator saturates. For comparison in tests only.
  kUnclampedCommand,
};

template <typename T>
struct AdrcOptions {
  int observer_order = 2;  ///< n of (5.12)–(5.16): 2, 3, 4 for Tables 9.4–9.5
  EsoDiscretization discretization = EsoDiscretization::kZohCurrent;
  AdrcFeedback feedback = AdrcFeedback::kMeasurement;
  EsoInput eso_input = EsoInput::kClampedCommand;
  /// Adds sgn(b0)·ṙ to u0 so the cancelled plant ẏ ≈ sgn(b0)·u0 follows a shaped reference without
  /// lag (two-degree-of-freedom ADRC). Off by default: the thesis has no feedforward.
  bool reference_rate_feedforward = false;
  /// Anti-windup of the PD's integrator, if I ≠ 0 (Appendix C's rotational ADRC has one): it stops
  /// integrating while the torque is saturated in the direction it pushes.
  AntiWindupMode anti_windup = AntiWindupMode::kClamping;
};

/// 5.1.2 active disturbance rejection controller (Fig. 5.4): an extended state observer (5.12)–
/// (5.16), (5.25)–(5.29) estimates the lumped disturbance f of ẏ = f + b0·u, and the control
///
///   u = sat( u0/|b0| − f̂/b0 ),   u0 = C(s)·e,   C(s) = P + I/s + D·N·s/(s + N),
///
/// cancels it, so the plant seen by the PD is the integrator ẏ ≈ sgn(b0)·u0.
///
/// Sign convention (why u0/|b0| and not u0/b0): the thesis writes the vertical plant with the input
/// entering as −bv·uv (5.3) and tunes every vertical controller with negative gains (Appendix B:
/// P = −667, D = −107), like the plant GPv = −1/(Ms + Kf) (5.31). So the cancelled plant keeps the
/// plant's sign and the PD is designed for ẏ = −u0 (vertical) or ẏ = +u0 (rotational, (5.19)).
/// With the gains of Appendix B this is also the only stable reading. For ẏ = −u0 the loop with
/// the filtered derivative has the characteristic polynomial s² + (N·(1 − D) − P)·s − P·N: a fast
/// pole at s ≈ −N·(1 − D) = −3.1e5 rad/s and the speed loop at s ≈ P/(1 − D) = −6.2 rad/s. For
/// ẏ = +u0 it is s² + (N·(1 + D) + P)·s + P·N, with a pole at s ≈ −N·(1 + D) = +3.0e5 rad/s.
///
/// Input gain: b0 is per N·m of motor torque command, signed. For the hoist, the thesis's bv = 1/M
/// is per newton at the hook, and the hook force is (n/r)·RG·τM (3.2), (3.19); so
/// b0 = −n·RG/(r·M) (VerticalInputGain). For the top drive b0 = +1/Ir (5.18) (RotationalInputGain).
///
/// The ESO receives the applied (clamped) torque, so its extended state does not wind up while the
/// actuator saturates (see ExtendedStateObserver). Update() is allocation-free.
///
/// Warning: sampled at h (backward-Euler filter, ideal actuator), that fast pole becomes
/// z ≈ (1 − h·|D|·N)/(1 + N·h), so the loop needs h < 2/(N·(|D| − 1)): 6.6e-6 s for Appendix B's
/// initial gains, 4.7e-6 s for the optimised ones. It also
/// needs an actuator much faster than the derrick default (ωn = 200 rad/s); the tests use the ideal
/// actuator (tests/lib/control/adrc_test.cc).
template <typename T>
class Adrc final {
 public:
  /// Throws InputError for h ≤ 0, u_max ≤ 0, b0 = 0, and whatever the PID and ESO reject.
  Adrc(const AdrcGains<T>& gains, double sample_time, const T& torque_limit, const AdrcOptions<T>& options = {})
      : g_(gains),
        o_(options),
        h_(sample_time),
        u_max_(torque_limit),
        pd_(gains.pd, sample_time, T(std::numeric_limits<double>::infinity()), AntiWindup<T>{options.anti_windup, {}}),
        eso_(MakeEsoParams(gains, options), sample_time) {
    if (!(ValueOf(torque_limit) > 0.0)) throw InputError("Adrc: torque limit must be > 0");
    if (ValueOf(gains.b0) == 0.0) throw InputError("Adrc: input gain b0 must be nonzero");
    b0_sign_ = ValueOf(gains.b0) > 0.0 ? 1.0 : -1.0;
  }

  /// One sample: returns the motor torque command, |u| ≤ u_max.
  T Update(const LoopInput<T>& in) {
    const T applied = o_.eso_input == EsoInput::kActuatorTorque     ? in.actuator_torque
                      : o_.eso_input == EsoInput::kUnclampedCommand ? unsaturated_
                                                                    : last_command_;
    eso_.Update(in.measurement, applied);
    const T y = o_.feedback == AdrcFeedback::kMeasurement ? in.measurement : eso_.output_estimate();
    const T e = in.reference - y;
    // ∂u/∂u0 = 1/|b0| > 0, so "the torque is stuck high" blocks an increase of u0.
    T u0 = pd_.Update(e, e, saturation_);
    if (o_.reference_rate_feedforward) u0 += T(b0_sign_) * in.reference_rate;
    unsaturated_ = u0 / Abs(g_.b0) - eso_.disturbance() / g_.b0;
    const T u = Clamp(unsaturated_, T(-u_max_), u_max_);
    const double excess = ValueOf(unsaturated_) - ValueOf(u);
    saturation_ = excess > 0.0 ? 1 : (excess < 0.0 ? -1 : 0);
    last_command_ = u;
    pd_output_ = u0;
    return u;
  }

  void Reset() {
    pd_.Reset();
    eso_.Reset();
    last_command_ = T(0.0);
    unsaturated_ = T(0.0);
    pd_output_ = T(0.0);
    saturation_ = 0;
  }

  /// Bumpless transfer: the next Update(in) returns `current_output` (clamped; exactly when e = 0 or
  /// with the predictor forms, else within O((ω0·h)²) of the PD term). The PD starts
  /// unbiased (integrator 0, derivative primed with the present error), and the ESO starts at
  /// ẑ1 = y with the extended state that makes the cancellation match: f̂ = sgn(b0)·u0 − b0·u.
  /// For a loop at rest, that is the disturbance that holds it there, f = −b0·u.
  void Initialize(const LoopInput<T>& in, const T& current_output) {
    const T u = Clamp(current_output, T(-u_max_), u_max_);
    const T y = in.measurement;
    const T e = in.reference - y;
    pd_.Initialize(e, T(g_.pd.p * e));
    T u0 = g_.pd.p * e;
    if (o_.reference_rate_feedforward) u0 += T(b0_sign_) * in.reference_rate;
    // The next Update() first corrects the ESO with y; at e = 0 that correction is zero and the
    // output is exactly u. Otherwise it moves f̂ by O((ω0·h)²·u0), a negligible bump.
    eso_.Initialize(y, T(T(b0_sign_) * u0 - g_.b0 * u));
    last_command_ = u;
    unsaturated_ = u;
    saturation_ = 0;
  }

  const ExtendedStateObserver<T>& observer() const { return eso_; }
  const FilteredPid<T>& pd() const { return pd_; }
  const AdrcGains<T>& gains() const { return g_; }
  const AdrcOptions<T>& options() const { return o_; }
  double sample_time() const { return h_; }
  /// u0 and the unclamped command of the last sample.
  const T& pd_output() const { return pd_output_; }
  const T& unsaturated_output() const { return unsaturated_; }

 private:
  static EsoParams<T> MakeEsoParams(const AdrcGains<T>& g, const AdrcOptions<T>& o) {
    EsoParams<T> p;
    p.order = o.observer_order;
    p.relative_degree = 1;
    p.omega0 = g.omega0;
    p.b0 = g.b0;
    p.discretization = o.discretization;
    if (o.observer_order < 2) throw InputError("Adrc: observer order must be >= 2 (one extended state)");
    return p;
  }

  AdrcGains<T> g_;
  AdrcOptions<T> o_;
  double h_;
  T u_max_;
  FilteredPid<T> pd_;
  ExtendedStateObserver<T> eso_;
  double b0_sign_ = 1.0;
  T last_command_ = T(0.0);
  T unsaturated_ = T(0.0);
  T pd_output_ = T(0.0);
  int saturation_ = 0;
};

/// b0 of the hoist per N·m of motor torque at hook position x: −n·RG/(r(x)·M(x)), from (3.2),
/// (3.18)–(3.19) and (5.2)–(5.3). M depends on the pipe count the plant was built with, and r on
/// the drum layer at x; the thesis fixes b0 for a nominal pipe count, so this is evaluated once.
template <typename T>
T VerticalInputGain(const model::HoistPlant<T>& plant, const T& x = T(0.0)) {
  const model::HookLoad<T> load = plant.motion().LoadAt(x);
  return -plant.motion().hook().lines * plant.gear_ratio() / (load.drum.radius * load.equivalent_mass);
}

/// b0 of the top drive per N·m: br = 1/Ir (5.18), Ir the top-drive lump of the string model.
template <typename T>
T RotationalInputGain(const model::TorsionalString<T>& string) {
  return T(1.0) / string.params().ir;
}

static_assert(LoopController<Adrc<double>, double>, "Adrc implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/adrc.cc.
extern template class Adrc<double>;

}  // namespace derrick::control
