#pragma once

#include <cmath>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/model/hook.h"
#include "derrick/model/rig_params.h"
#include "derrick/scalar.h"

namespace derrick::control {

// Hook speed profile of thesis 5.5, (5.68)–(5.72) and Table 5.1, used again for the prototype in
// (10.11)–(10.12). Sign convention: hook position x and speed v are positive downward (model::
// VerticalMotion), so a positive joystick ratio lowers the hook, a negative one hoists it.

/// (5.68) vertical speed level VSL = VSLmax·RJS·Ws0/Ws.
///
/// RJS ∈ [−1, 1] is the joystick ratio (clamped to that range: a joystick cannot command more
/// than full deflection), Ws the submerged hook weight and Ws0 = (mca0 + mT)·g·BF the weight with no
/// pipes. The load ratio Ws0/Ws is capped at 1 because VSLmax is "the maximum allowed level with no
/// pipes": a hook hanging slightly lighter than Ws0 (less cable paid out than at x = 0) must not
/// raise the limit. With the field rig and 100 pipes, 120 ft/min·51 t/151 t ≈ 40.5 ft/min (9.5.4).
template <typename T>
T VerticalSpeedLevel(const T& vsl_max, const T& joystick_ratio, const T& ws0, const T& ws) {
  const T rjs = Clamp(joystick_ratio, T(-1.0), T(1.0));
  const T load = Min(T(ws0 / ws), T(1.0));
  return vsl_max * rjs * load;
}

/// Ws0 = (mca0 + mT)·g·BF of (5.68), N.
template <typename T>
T NoPipeSubmergedWeight(const model::HookParams<T>& hook, const T& m_cable0) {
  return (m_cable0 + hook.m_top) * hook.g * hook.buoyancy;
}
/// The same from a rig preset.
double NoPipeSubmergedWeight(const model::RigParams& p);

/// ωn·ti of Table 5.1: the root x of (1 + x)·e^(−x) = α, the time (in units of 1/ωn) at which the
/// critically damped deceleration (5.71) has fallen to α·VSL. α ∈ (0, 1]; α = 0 gives +∞.
/// Throws InputError for α outside [0, 1]. Table 5.1 prints the roots rounded: 2.99, 3.89, 4.74,
/// 6.64, 9.2 (the exact ones are 2.9943, 3.8897, 4.7439, 6.6384, 9.2334).
double DecelerationTimeConstant(double alpha);

/// (5.72) Di·ωn/VSL = 2 − (x + 2)·e^(−x) at x = ωn·ti (+∞ gives 2).
double DecelerationDistanceCoefficientAt(double wn_ti);

/// (5.72) Di·ωn/VSL for the α of Table 5.1: the distance covered by the deceleration (5.71) until
/// the speed has fallen to α·VSL, at the exact root x(α).
///
/// Table 5.1 prints 1.7491, 1.8796, 1.9411, 1.9887, 1.9989, 2 for α = 0.2, 0.1, 0.05, 0.01, 0.001,
/// 0. Those are (5.72) evaluated at the *rounded* ti of its second column; at the exact roots this
/// function returns 1.74993, 1.87955, 1.94130, 1.98869, 1.99890, 2, which differ from the table by
/// at most 8.3e-4 (α = 0.2). We use the exact roots, so that the distance is the one the profile
/// actually covers; DecelerationDistanceCoefficientAt(2.99) etc. reproduces the printed table.
double DecelerationDistanceCoefficient(double alpha);

/// (5.72) Di = VSL·(2 − (ωn·ti + 2)·e^(−ωn·ti))/ωn, m, for ξ = 1 (the thesis's choice). Di has the
/// sign of VSL.
template <typename T>
T DecelerationDistance(const T& vsl, const T& wn, double alpha) {
  return vsl / wn * T(DecelerationDistanceCoefficient(alpha));
}

/// Di·ωn/VSL for any damping ratio ξ > 0: the distance the unit deceleration from cruise
/// (r = 1, ṙ = 0, input 0) of (5.70) covers until r ≤ α, computed by stepping the exact
/// discretisation at ωn·h = 1e-3 and interpolating the crossing (accurate to about 1e-6). For ξ = 1
/// it agrees with DecelerationDistanceCoefficient(). For α = 0 it is 2ξ when ξ ≥ 1; for ξ < 1 the
/// response overshoots through zero, and the distance is taken to the first zero crossing (where
/// the position trip cuts the reference). If r never falls to α before ωn·t = 1e4 (ξ ≫ 1 and α
/// tiny), 2ξ is returned.
double DecelerationDistanceCoefficient(double alpha, double zeta);

/// A shaped reference at one sample: the speed and its rate, for LoopInput::reference and
/// LoopInput::reference_rate.
template <typename T>
struct ShapedReference {
  T speed;  ///< r, m/s
  T rate;   ///< ṙ, m/s²
};

namespace internal {
/// exp(M) of a small fixed-size matrix by scaling and squaring of a 20-term Taylor series. Generic
/// over the scalar (double or Jet), which Eigen's MatrixFunctions module is not. The scaling keeps
/// ‖M‖∞/2^s ≤ 0.5, where the truncation error is below 1e-25.
template <typename T, int N>
Eigen::Matrix<T, N, N> ExpSmall(const Eigen::Matrix<T, N, N>& m) {
  double norm = 0.0;
  for (int i = 0; i < N; ++i) {
    double row = 0.0;
    for (int j = 0; j < N; ++j) row += std::abs(ValueOf(m(i, j)));
    norm = std::max(norm, row);
  }
  int s = 0;
  while (norm > 0.5) {
    norm *= 0.5;
    ++s;
  }
  const Eigen::Matrix<T, N, N> a = m * T(std::ldexp(1.0, -s));
  Eigen::Matrix<T, N, N> result = Eigen::Matrix<T, N, N>::Identity();
  Eigen::Matrix<T, N, N> term = Eigen::Matrix<T, N, N>::Identity();
  for (int k = 1; k <= 20; ++k) {
    term = (term * a) / T(static_cast<double>(k));
    result += term;
  }
  for (int i = 0; i < s; ++i) result = result * result;
  return result;
}
}  // namespace internal

/// (5.69)–(5.70), (10.11): the second-order acceleration/deceleration shaping
///
///   r(s) = ωn²/(s² + 2ξωn·s + ωn²) · level(s),
///
/// discretised exactly for a level held constant over each sample (zero-order hold), so its samples
/// are those of the continuous response: for a step to VSL with ξ = 1,
/// r(t) = VSL·(1 − (1 + ωn·t)·e^(−ωn·t)), and the deceleration from VSL is (5.71). The largest
/// acceleration of that step is VSL·ωn/e, at t = 1/ωn. The filter also integrates the distance
/// ∫r·dt exactly, which the position trip uses.
///
/// Update(level) returns the reference at the current sample and then advances the filter with
/// `level` held until the next one; the filter is strictly proper, so a step in the level shows
/// one sample later. Allocation-free; ωn and ξ are T, so tuning can differentiate through them.
template <typename T>
class SecondOrderShaper final {
 public:
  SecondOrderShaper(const T& wn, const T& zeta, double sample_time) : wn_(wn), zeta_(zeta), h_(sample_time) {
    if (!(ValueOf(wn) > 0.0) || !(ValueOf(zeta) > 0.0) || !(sample_time > 0.0)) {
      throw InputError("second-order shaper: need wn > 0, zeta > 0 and sample_time > 0");
    }
    // Augmented [p, r, ṙ | level]: its exponential gives the transition Φ and the input column Γ.
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Zero();
    m(0, 1) = T(1.0);
    m(1, 2) = T(1.0);
    m(2, 1) = -wn * wn;
    m(2, 2) = T(-2.0) * zeta * wn;
    m(2, 3) = wn * wn;
    const Eigen::Matrix<T, 4, 4> e = internal::ExpSmall<T, 4>(T(h_) * m);
    phi_ = e.template topLeftCorner<3, 3>();
    gamma_ = e.template topRightCorner<3, 1>();
    Reset();
  }

  /// Returns {r, ṙ} now, then holds `level` (m/s) for one sample.
  ShapedReference<T> Update(const T& level) {
    const ShapedReference<T> out{z_[1], z_[2]};
    z_ = (phi_ * z_ + gamma_ * level).eval();
    return out;
  }

  /// Restart at speed r and rate ṙ, with the integrated distance set to 0.
  void Reset(const T& speed = T(0.0), const T& rate = T(0.0)) {
    z_ << T(0.0), speed, rate;
  }
  /// Cut r and ṙ to 0 (a drive that stops), keeping the integrated distance.
  void Stop() {
    z_[1] = T(0.0);
    z_[2] = T(0.0);
  }

  const T& speed() const { return z_[1]; }
  const T& rate() const { return z_[2]; }
  /// ∫r·dt since the last Reset(), m.
  const T& distance() const { return z_[0]; }
  /// The distance still covered if the level drops to 0 now: ∫₀^∞ r·dt = 2ξ·r/ωn + ṙ/ωn²
  /// (= −[1 0]·A⁻¹·[r ṙ]ᵀ of the filter's state matrix A). At cruise (ṙ = 0, ξ = 1) it is
  /// Di(α = 0) = 2·VSL/ωn of Table 5.1.
  T StoppingDistance() const { return T(2.0) * zeta_ * z_[1] / wn_ + z_[2] / (wn_ * wn_); }

  const T& wn() const { return wn_; }
  const T& zeta() const { return zeta_; }
  double sample_time() const { return h_; }

 private:
  T wn_, zeta_;
  double h_;
  Eigen::Matrix<T, 3, 3> phi_;
  Eigen::Matrix<T, 3, 1> gamma_;
  Eigen::Matrix<T, 3, 1> z_;  // [∫r, r, ṙ]
};

/// What the position trip is doing.
enum class TripPhase {
  kWaiting,       ///< joystick at zero or pushed away from the target: the hook does not move (9.5.3)
  kMoving,        ///< accelerating to or cruising at VSL
  kDecelerating,  ///< (5.70) deceleration started, Di before the target
  kArrived,       ///< speed reference fell to α·VSL and was cut to 0
};

/// Tripping to a position reference (5.3, 9.5.3): the hook moves toward the target at the speed
/// level VSL of (5.68), shaped by (5.69), and starts the deceleration (5.70) where the remaining
/// distance equals the distance the deceleration will cover, so that it stops at the target.
///
/// The deceleration point. The distance the deceleration covers from the present shaper state is
/// 2ξ·r/ωn + ṙ/ωn² (SecondOrderShaper::StoppingDistance), which at cruise with ξ = 1 is
/// Di(α = 0) = 2·VSL/ωn. With α > 0 the reference is cut to 0 when it has fallen to α·|VSL|, which
/// is what a real drive does with small speed references (5.5); the tail (Di(0) − Di(α)), taken at
/// cruise for the trip's ξ, is then not covered, so the trigger distance is Di(α) of Table 5.1.
/// The trigger is evaluated at the samples; it fires at the sample nearest to the exact point, so
/// the stop error from the sampling is at most |VSL|·h/2 (0.3 mm at 120 ft/min and h = 1 ms), plus
/// up to α·|VSL|·h because the cut-off, too, happens at a sample. When a
/// short trip decelerates before reaching VSL, the tail is approximate (it is taken from cruise).
///
/// The position is the measured hook position (m, positive down); the trip compares it with the
/// target each sample, as the thesis's travel-station logic does. As in 9.5.3, a joystick pushed
/// away from the target leaves the hook still, and the joystick scales the speed on the way.
/// Once the deceleration has started it is not interrupted. Allocation-free.
template <typename T>
class PositionTrip final {
 public:
  /// α ∈ [0, 1) is the cut-off ratio of Table 5.1 (0 = decelerate asymptotically to rest).
  PositionTrip(const T& wn, const T& zeta, double alpha, double sample_time)
      : shaper_(wn, zeta, sample_time),
        alpha_(alpha),
        tail_coefficient_(2.0 * ValueOf(zeta) - DecelerationDistanceCoefficient(alpha, ValueOf(zeta))) {}

  /// A new target (m, positive down) re-arms the trip from the present shaper state.
  void SetTarget(const T& target) {
    target_ = target;
    phase_ = TripPhase::kWaiting;
  }

  /// One sample: `position` is the measured hook position, `speed_level` the signed VSL of (5.68).
  ShapedReference<T> Update(const T& position, const T& speed_level) {
    // The cut-off is tested on the present sample before the filter advances, so the distance is
    // integrated no further than the sample at which r fell to α·|VSL|. It compares the speed along
    // the direction of travel, not |r|: an underdamped deceleration (ξ < 1) can step across zero
    // within one sample, and |r| would then miss the cut until the next swing.
    const double along = ValueOf(level_at_trigger_) >= 0.0 ? 1.0 : -1.0;
    if (phase_ == TripPhase::kDecelerating &&
        along * ValueOf(shaper_.speed()) <= alpha_ * ValueOf(Abs(level_at_trigger_))) {
      phase_ = TripPhase::kArrived;
      shaper_.Stop();
    }
    if (phase_ == TripPhase::kArrived) return shaper_.Update(T(0.0));
    const T remaining = target_ - position;
    T level(0.0);
    if (phase_ != TripPhase::kDecelerating) {
      const bool toward = ValueOf(speed_level) * ValueOf(remaining) > 0.0;
      level = toward ? speed_level : T(0.0);
      if (toward) {
        level_at_trigger_ = speed_level;
        phase_ = TripPhase::kMoving;
      } else if (ValueOf(Abs(shaper_.speed())) == 0.0) {
        phase_ = TripPhase::kWaiting;
      }
      // Stopping distance toward the target, less the tail that the α cut-off will not cover.
      const double dir = ValueOf(remaining) >= 0.0 ? 1.0 : -1.0;
      const T stop = T(dir) * shaper_.StoppingDistance() -
                     T(tail_coefficient_) * Abs(level_at_trigger_) / shaper_.wn();
      const T half_step = T(0.5 * shaper_.sample_time()) * Abs(shaper_.speed());
      if (ValueOf(Abs(shaper_.speed())) > 0.0 && ValueOf(T(Abs(remaining) - stop)) <= ValueOf(half_step)) {
        phase_ = TripPhase::kDecelerating;
        level = T(0.0);
      }
    }
    return shaper_.Update(level);
  }

  /// Back to rest, waiting, with the same target.
  void Reset() {
    shaper_.Reset();
    phase_ = TripPhase::kWaiting;
    level_at_trigger_ = T(0.0);
  }

  TripPhase phase() const { return phase_; }
  const T& target() const { return target_; }
  const SecondOrderShaper<T>& shaper() const { return shaper_; }

 private:
  SecondOrderShaper<T> shaper_;
  double alpha_;
  double tail_coefficient_;  // (Di(0) − Di(α))·ωn/VSL at cruise
  T target_ = T(0.0);
  T level_at_trigger_ = T(0.0);
  TripPhase phase_ = TripPhase::kWaiting;
};

}  // namespace derrick::control
