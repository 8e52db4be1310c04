#pragma once

#include <algorithm>
#include <cmath>

#include "derrick/control/drilling_references.h"
#include "derrick/input_error.h"
#include "derrick/scalar.h"
#include "derrick/units/units.h"

namespace derrick::control {

// Weight-on-bit limiting while drilling, thesis 5.6, (5.73)–(5.75), results in 9.2.5.
//
// Each limiter maps (measured W, the driller's references ROP and ωref) to modified references for
// the hook-speed loop and the top-drive speed loop, once per sample. Write e = (W − Wmax)/Wmax.
//
//   (5.73) architecture 1, lower the ROP:   W > Wmax → v = ROP − ROP·e
//   (5.74) architecture 2, raise the RPM:   W > Wmax → ω = ωref + ωref·e
//   (5.75) architecture 3, RPM first, up to ωmax, then the ROP:
//          W > Wmax → ω = ωref + ωref·e; if that exceeds ωmax, ω = ωmax and v = ROP − ROP·e.
//          ((5.75) as printed sets "v = ωref + ωref·e" in the last branch, which mixes a speed into
//          a rate of penetration; the text — "the vertical speed reference decreases by the weight
//          on bit increase rate" — and 9.2.5 say v = ROP − ROP·e, which is used here.)
//
// Two forms of each law (WobLimitForm):
//
// kAsPrinted applies the formulas to the driller's references, as printed. This is a proportional
// correction with a steady-state excess: on a bit where W = k·v, (5.73) settles where
// W = k·ROP·(2 − W/Wmax), i.e. W* = 2q/(1 + q)·Wmax with q = k·ROP/Wmax, above Wmax whenever the
// unlimited W (q·Wmax) is; on the bit of (3.33), W ∝ v/ω, (5.74) settles at W* = √(q)·Wmax.
// For W > 2·Wmax, (5.73) as printed turns the hook speed negative (the bit is lifted).
//
// kIncremental (the default) accumulates the correction. Its state σ ∈ (0, 1] is the fraction of
// the driller's WOB (the W that the references would give) that is allowed, updated each sample by
//
//   σ_k = min(1, σ_{k−1}·(Wmax/W)^g),
//
// and each architecture realises σ with its own actuator:
//   (1) v = σ·ROP;   (2) ω = ωref/σ, at most ωmax;
//   (3) ω = min(ωref/σ, ωmax) and v = ROP·σ·ω/ωref, so v < ROP only when ω = ωmax, and on the way
//       back the ROP is restored before the RPM (ROP is the economic priority of 5.6).
// With g = 1 and a small excess e, (Wmax/W) = 1/(1 + e) ≈ 1 − e, so one sample from σ = 1 is
// (5.73)'s v = ROP − ROP·e and (5.74)'s ω = ωref + ωref·e to first order. Why accumulate: W ∝ v/ω
// in (3.33) (depth of cut 2πv/ω), so σ is integral action on log W with unit plant gain. With g = 1
// one sample brings a static bit exactly to W = Wmax; while the references are held it stays there,
// and when they change by a relative δ per sample W ≤ (1 + δ)·Wmax. That is what 9.2.5 reports
// ("limit the weight on bit level at 650 lb"). W ≤ 0 (off bottom) sets σ = 1 at once.
// σ is floored where the actuator can do no more (ωref/ωmax in (2)) or at 1e-6 (so the
// multiplicative law can always recover), which is the anti-windup.
//
// Tuning g: 1 suits a W that follows the commands within one sample. When the measured W lags the
// commands (hook and string dynamics, a load-cell filter with time constant τ), use g ≈ h/τ, or
// the loop of limiter and plant oscillates; 0 < g < 2 is required even for a static bit.
//
// Scalars: the state is T, so a loop that tuning differentiates carries derivatives through the
// limiter; the limits are configuration (double). Allocation-free.

enum class WobLimitForm { kAsPrinted, kIncremental };

struct WobLimiterOptions {
  double wob_max = 650.0 * units::kPoundForce;  ///< Wmax, N (Appendix A: 650 lb)
  double omega_max = 220.0 * units::kRpm;       ///< ωmax of (5.75), rad/s (Appendix A: 220 rpm)
  WobLimitForm form = WobLimitForm::kIncremental;
  double gain = 1.0;                            ///< g of the incremental form, 0 < g < 2

  /// Throws InputError for a non-positive limit or a gain outside (0, 2).
  void Validate() const {
    if (!(wob_max > 0.0) || !std::isfinite(wob_max)) throw InputError("WOB limiter: wob_max must be finite and > 0");
    if (!(omega_max > 0.0)) throw InputError("WOB limiter: omega_max must be > 0");
    if (!(gain > 0.0 && gain < 2.0)) throw InputError("WOB limiter: gain must be in (0, 2)");
  }
};



namespace internal {
/// σ of the incremental form (see above).
template <typename T>
class WobScale {
 public:
  T Update(const T& wob, const WobLimiterOptions& o, double floor) {
    using std::pow;
    if (ValueOf(wob) <= 0.0) {
      sigma_ = T(1.0);
    } else {
      sigma_ = Clamp(T(sigma_ * pow(T(o.wob_max) / wob, o.gain)), T(std::min(floor, 1.0)), T(1.0));
    }
    return sigma_;
  }
  void Reset() { sigma_ = T(1.0); }
  const T& value() const { return sigma_; }

 private:
  T sigma_ = T(1.0);
};
inline constexpr double kScaleFloor = 1e-6;
}  // namespace internal

/// (5.73) architecture 1: lower the hook speed (ROP) reference while W > Wmax; ω passes through.
template <typename T>
class RopWobLimiter final {
 public:
  explicit RopWobLimiter(const WobLimiterOptions& o = {}) : o_(o) { o_.Validate(); }

  DrillingReferences<T> Update(const T& wob, const DrillingReferences<T>& ref) {
    DrillingReferences<T> out = ref;
    const T rop = ref.hook_speed;
    if (o_.form == WobLimitForm::kAsPrinted) {
      if (ValueOf(wob) > o_.wob_max) out.hook_speed = rop - rop * (wob - T(o_.wob_max)) / T(o_.wob_max);
    } else {
      out.hook_speed = scale_.Update(wob, o_, internal::kScaleFloor) * rop;
    }
    return out;
  }
  void Reset() { scale_.Reset(); }
  /// σ of the incremental form (1 in the printed form).
  const T& scale() const { return scale_.value(); }
  const WobLimiterOptions& options() const { return o_; }

 private:
  WobLimiterOptions o_;
  internal::WobScale<T> scale_;
};

/// (5.74) architecture 2: raise the top-drive speed reference while W > Wmax; v passes through.
/// The incremental form is bounded by ωmax, the rig's rotary-speed limit (Appendix A), and σ is
/// floored at ωref/ωmax, because a W that does not fall with ω (a bit that is not the drag bit of
/// (3.33)) would otherwise wind σ down without end. The printed form is unbounded, as printed.
template <typename T>
class RotarySpeedWobLimiter final {
 public:
  explicit RotarySpeedWobLimiter(const WobLimiterOptions& o = {}) : o_(o) { o_.Validate(); }

  DrillingReferences<T> Update(const T& wob, const DrillingReferences<T>& ref) {
    DrillingReferences<T> out = ref;
    const T w_ref = ref.rotary_speed;
    if (o_.form == WobLimitForm::kAsPrinted) {
      if (ValueOf(wob) > o_.wob_max) out.rotary_speed = w_ref + w_ref * (wob - T(o_.wob_max)) / T(o_.wob_max);
    } else if (ValueOf(w_ref) > 0.0) {
      const T sigma = scale_.Update(wob, o_, ValueOf(w_ref) / o_.omega_max);
      out.rotary_speed = Min(T(w_ref / sigma), Max(w_ref, T(o_.omega_max)));
    }
    return out;
  }
  void Reset() { scale_.Reset(); }
  const T& scale() const { return scale_.value(); }
  const WobLimiterOptions& options() const { return o_; }

 private:
  WobLimiterOptions o_;
  internal::WobScale<T> scale_;
};

/// (5.75) architecture 3: raise ω up to ωmax first, and lower the ROP only for the part of the
/// excess that ωmax leaves; on the way back, restore the ROP first, then ω.
template <typename T>
class CombinedWobLimiter final {
 public:
  explicit CombinedWobLimiter(const WobLimiterOptions& o = {}) : o_(o) { o_.Validate(); }

  DrillingReferences<T> Update(const T& wob, const DrillingReferences<T>& ref) {
    DrillingReferences<T> out = ref;
    const T rop = ref.hook_speed, w_ref = ref.rotary_speed;
    const T w_max = Max(w_ref, T(o_.omega_max));
    if (o_.form == WobLimitForm::kAsPrinted) {
      if (ValueOf(wob) > o_.wob_max) {
        const T e = (wob - T(o_.wob_max)) / T(o_.wob_max);
        const T w = w_ref + w_ref * e;
        if (ValueOf(w) <= ValueOf(w_max)) {
          out.rotary_speed = w;
        } else {
          out.rotary_speed = w_max;
          out.hook_speed = rop - rop * e;
        }
      }
    } else if (ValueOf(w_ref) > 0.0) {
      const T sigma = scale_.Update(wob, o_, internal::kScaleFloor);
      out.rotary_speed = Min(T(w_ref / sigma), w_max);
      // W ∝ v/ω: the part of σ that ωmax cannot deliver comes off the ROP.
      out.hook_speed = rop * sigma * out.rotary_speed / w_ref;
    }
    return out;
  }
  void Reset() { scale_.Reset(); }
  const T& scale() const { return scale_.value(); }
  const WobLimiterOptions& options() const { return o_; }

 private:
  WobLimiterOptions o_;
  internal::WobScale<T> scale_;
};

}  // namespace derrick::control
