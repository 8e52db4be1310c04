#pragma once

#include <cmath>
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
  using std::abs;
  using std::sqrt;
  if (ValueOf(g.i) == 0.0) return T(0.0);
  const T ti_td = g.d / g.i;
  if (ValueOf(ti_td) > 0.0) return T(1.0) / sqrt(ti_td);
  if (ValueOf(g.p) != 0.0) return Abs(T(g.i / g.p));
  return Abs(g.i);
}

/// One discrete PID sample by sample at the period h, with its output clamped to [−limit, limit].
///
/// Discretisation (stated, since tuned gains depend on it):
/// - integral: forward Euler, xI[k+1] = xI[k] + h·I·e[k] (the Simulink discrete PID default), with
///   the integrator state xI kept in output units, so a gain change does not bump the output;
/// - derivative: backward Euler of D·N·s/(s + N), d[k] = (d[k−1] + D·N·(e[k] − e[k−1]))/(1 + N·h).
///   Backward Euler is stable for every N·h. The thesis's filters are fast (Ni = 23788 rad/s, so
///   N·h = 24 at h = 1 ms), where Tustin's pole (1 − N·h/2)/(1 + N·h/2) → −1 would ring.
/// - back-calculation: the tracking term is integrated implicitly,
///   xI[k+1] = (xI[k] + h·(I·e + Kt·(sat(u) − P·e − d)))/(1 + h·Kt),
///   which is unconditionally stable and for h·Kt → ∞ leaves the output exactly at the limit.
///   (Forward Euler of the same term diverges for h·Kt > 2; the thesis's inner loop has Kt ≈ 6000/s.)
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
  T Update(const T& error, const T& derivative_input) {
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
        integral_ = (integral_ + h * (g_.i * error + kt_ * (output - p_plus_d))) / (T(1.0) + h * kt_);
        break;
      case AntiWindupMode::kClamping: {
        const double push = ValueOf(g_.i) * ValueOf(error);
        const double u = ValueOf(unsaturated_), lim = ValueOf(limit_);
        const bool saturating = (u > lim && push > 0.0) || (u < -lim && push < 0.0);
        if (!saturating) integral_ += h * g_.i * error;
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

}  // namespace derrick::control
