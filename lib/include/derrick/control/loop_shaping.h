#pragma once

// Loop-shaping speed controller (LSC), thesis 5.1.3, (5.30)–(5.37), and its prototype version
// 10.4.4.3, (10.7)–(10.10).
//
// The design inverts the plant and puts a chosen open loop in its place:
//
//   K(s) = W(s) · G(s)⁻¹,    so that    L(s) = K(s)·G(s) = W(s),                   (5.32), (5.36), (10.7)
//
//   W(s) = ((s + ω1)/s)^m · 1/(s/ω1 + 1) · 1/(s/ω2 + 1)^n,    ω1 = ωc/k1,  ω2 = k2·ωc,
//
// with m integrators below ω1 (zero steady-state error to steps for m ≥ 1, to ramps for m = 2), a
// −20 dB/decade slope between ω1 and ω2, and n extra roll-off poles beyond ω2 against sensor noise.
// The field presets are (5.33): ω1 = ωc/2, ω2 = 2ωc (k1 = k2 = 2), and (5.37): ω1 = ωc/10,
// ω2 = 10ωc (k1 = k2 = 10); the prototype's (10.7) makes k1, k2 free.
//
// Reading of the text. The PDF extraction garbles the fractions of (5.32), (5.36), (10.7) and
// (10.9), but (10.10) writes the m = 2, n = 1 controller out as polynomials, and its first factor,
//   [(k2/k1)ωc² s² + (2k2/k1²)ωc³ s + (k2/k1³)ωc⁴] / [s⁴ + (1/k1 + k2)ωc s³ + (k2/k1)ωc² s²]
//   = ω1ω2 (s + ω1)² / (s² (s + ω1)(s + ω2)),
// is exactly W above; the zero and pole counts the thesis gives (3 zeros and 4 poles for both field
// controllers, 4 and 5 for (10.10)) agree with it too. W is implemented with the common factor
// (s + ω1) cancelled, W = ω1·ω2^n·(s + ω1)^(m−1) / (s^m (s + ω2)^n) for m ≥ 1, which is the same
// function with one state fewer. Exact common factors s of W and G⁻¹ (a plant with Kf = 0) are
// cancelled as well, so the realisation is minimal where the cancellation is exact.
//
// Two consequences worth knowing:
//  - ωc is the thesis's name ("open-loop bandwidth"), not the gain crossover of this W: for
//    ω1 ≪ ω2 the crossover is ≈ 1.27·ω1 for m = 2 and ≈ ω1 for m = 1. The actual crossover is
//    reported by Margins().
//  - (5.32) carries a minus sign in front of W. Read literally with GPv⁻¹ = −(Ms + Kf), it would make
//    L = −W, unstable in negative feedback; read with GPv⁻¹ standing for (Ms + Kf), it is K = W·GPv⁻¹.
//    The implementation is K = W·G⁻¹ for every plant, as (5.36) and (10.7) write it, so the vertical
//    controller comes out as K = −W·(Ms + Kf), negative like Appendix B's gains.
//
// Use:
//
//   LoopShapingController<double> lsc(FieldVerticalLoopShaping(), VerticalDesignPlant(m, kf), 1e-4);
//   const lti::StabilityMargins design = lsc.Margins();          // continuous L = K·G
//   const lti::StabilityMargins sampled = lsc.SampledMargins();  // Tustin K, ZOH G, at h
//   for (...) torque = lsc.Update({reference, measured_speed, 0.0, 0.0});
//
// What the presets give (continuous L; tests/lib/control/loop_shaping_test.cc checks each):
//   (5.33) vertical    PM 33.8° at 492.5 rad/s, GM ∞   (thesis: PM ≈ 85°, GM ≈ 70 dB)
//   (5.37) rotational  PM 89.4° at 100.0 rad/s, GM ∞   (thesis: PM ≈ 88°, GM ≈ 120 dB)
//   10.4.4.3, k1 = k2 = 2     PM 33.8° at 0.0616 rad/s (thesis: PM ≈ 35°, GM ≈ 80 dB)
//   Table 10.3, k1 50, k2 40  PM 51.8° at 2.54e-3 rad/s (thesis: PM ≈ 45°, GM ≈ 120 dB)
// W's phase only tends to −180° at both ends, so the continuous GM is infinite; the finite GMs the
// thesis reads off its plots appear once the loop is sampled (20 dB more per decade of smaller h;
// Table 10.3 at h = 1 ms gives 120 dB, k1 = k2 = 2 gives 89.5 dB). No reading of (5.32)–(5.33)
// with m = 2 and ω1 = ωc/2 reaches the 85° quoted for the vertical loop.
//
// Realisation. K is built in T (so ωc, k1, k2 can be ceres::Jet and a tuner can differentiate
// through the design, as Table 10.2 and Appendix B tune ωc), realised in controllable canonical form
// and discretised by Tustin on the state space (lti::C2dTustin) at the controller's sample time,
// then run as an lti::DiscreteFilter on e = reference − measurement. The output is clamped to ±u_max.
//
// Anti-windup (not in the thesis's LSC, which 10.4.4 adds to the prototype's PID-based controllers):
// while the clamped output is saturated and the error pushes it further out (the sign of e times the
// sign of K's low-frequency gain), the filter state is held, the same conditional integration as
// PiController. Set `anti_windup = false` for the bare thesis structure.
//
// Misuse and limits:
//  - The plant is inverted exactly, so K is only as good as G. A plant with a right-half-plane zero
//    gives K an unstable pole that L = W hides: the margins look fine, the loop is not internally
//    stable. The identified STF1-C2 has such a zero (s = +6.25e-3 rad/s); the thesis uses it anyway
//    (Table 10.3). UnstableCompensatorPoles() counts them; check it.
//  - K must be proper: the plant's relative degree may be at most n + 1 (every plant here has 1);
//    InputError otherwise.
//  - The design cancels the design plant, nothing else. The field crossovers (≈ 500 and 100 rad/s)
//    are at or above the field actuator's ωn = 200 rad/s (3.1): with that actuator in the loop the
//    vertical design is unstable (PM −81.5°) and the rotational one keeps PM 43.6°, GM 11.7 dB.
//    The vertical K designed at 0 pipes keeps only PM 19.9° at 300 pipes (M 4.2 times larger).
//    MarginsWith(p) evaluates the design against any such plant.
//  - Tustin warps frequencies near the Nyquist frequency π/h. The design's ω2 should be well below
//    it; SampledMargins() shows what sampling does to the loop.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "derrick/control/loop_input.h"
#include "derrick/input_error.h"
#include "derrick/lti/discrete_filter.h"
#include "derrick/lti/discretization.h"
#include "derrick/lti/margins.h"
#include "derrick/lti/polynomial.h"
#include "derrick/lti/state_space.h"
#include "derrick/lti/transfer_function.h"
#include "derrick/scalar.h"

namespace derrick::control {

template <typename T>
struct LoopShapingParams {
  int m = 2;           ///< integrators of W below ω1 (the thesis's m), 0 ≤ m ≤ 4
  int n = 1;           ///< roll-off poles of W beyond ω2 (the thesis's n), 0 ≤ n ≤ 4
  T wc = T(800.0);     ///< ωc, the thesis's "open-loop bandwidth", rad/s
  T k1 = T(2.0);       ///< ω1 = ωc/k1 (10.7)
  T k2 = T(2.0);       ///< ω2 = k2·ωc (10.7)
  T u_max = T(1e5);    ///< |u| ≤ u_max, N·m
  bool anti_windup = true;  ///< hold the state while saturated and pushed further (see above)
};

/// Throws InputError naming the field if p is unusable (orders out of range, non-positive or
/// non-finite frequencies, factors or limit).
template <typename T>
void ValidateLoopShapingParams(const LoopShapingParams<T>& p) {
  const auto positive = [](const T& v, const char* name) {
    if (!(ValueOf(v) > 0.0) || !std::isfinite(ValueOf(v))) {
      std::ostringstream msg;
      msg << "loop shaping: " << name << " = " << ValueOf(v) << ", expected a positive finite number";
      throw InputError(msg.str());
    }
  };
  if (p.m < 0 || p.m > 4 || p.n < 0 || p.n > 4) {
    throw InputError("loop shaping: m = " + std::to_string(p.m) + ", n = " + std::to_string(p.n) +
                     ", expected integers from 0 to 4");
  }
  positive(p.wc, "wc");
  positive(p.k1, "k1");
  positive(p.k2, "k2");
  positive(p.u_max, "u_max");
}

/// (5.33) field vertical loop: ωcv = 800 rad/s, m = 2, n = 1, ω1 = ωc/2, ω2 = 2ωc; u_max is the
/// drawworks torque limit of RigParams (1e5 N·m). Appendix B tunes ωc to 1400 rad/s.
LoopShapingParams<double> FieldVerticalLoopShaping();
/// (5.37) field rotational loop: ωcr = 1000 rad/s, m = 1, n = 1, ω1 = ωc/10, ω2 = 10ωc; u_max is the
/// top-drive torque limit of RigParams (1e5 N·m). Appendix C tunes ωc from 800 to 1400 rad/s.
LoopShapingParams<double> FieldRotationalLoopShaping();
/// Table 10.3, the controller that ran on the prototype: ωc = 0.1 rad/s, k1 = 50, k2 = 40, m = 2,
/// n = 1, designed on the identified PrototypeStf1C2(); u_max is the prototype motor limit of
/// RigParams (15 N·m). The thesis's first attempt, k1 = k2 = 2, is the same with those factors.
LoopShapingParams<double> PrototypeLoopShaping();
/// Table 10.2, tuned in simulation on the first-principles prototype plant (10.8): ωc from 280
/// (initial) to 500 rad/s (optimised). The thesis does not restate m, n, k1, k2 for it; this preset
/// takes the field vertical structure (5.33), m = 2, n = 1, k1 = k2 = 2, u_max 15 N·m.
LoopShapingParams<double> PrototypeSimulatedLoopShaping(double wc = 500.0);

/// (5.31), (10.8) vertical design plant GPv = V/U = −1/(M s + Kf): hook speed per motor torque,
/// with M the equivalent mass (3.18) and Kf the mud friction. Throws InputError for M ≤ 0 or Kf < 0.
lti::TransferFunction VerticalDesignPlant(double equivalent_mass, double mud_friction);
/// (5.35) rotational design plant GPr = W/U = s/(I s² + c s + k) from (5.34)/(5.54), top-drive
/// speed per motor torque. (5.56) bounds I in [134.8, 1573] kg·m² and C in [2.593e3, 7.778e5]
/// N·m·s/rad over the pipe count, with k = 0.473 N·m/rad (StringConvention::kThesis).
lti::TransferFunction RotationalDesignPlant(double inertia, double damping, double stiffness);
/// (10.5) identified prototype model STF1-C1 = (2.657e-7 s + 6.697e-13)/(s² + 1.582e-3 s + 1.918e-7).
lti::TransferFunction PrototypeStf1C1();
/// (10.6) identified prototype model STF1-C2 = (−2.935e-6 s + 1.834e-8)/(s² + 3.974e-2 s + 9.968e-5).
lti::TransferFunction PrototypeStf1C2();

/// W(s) as coefficient vectors in T (see the header comment for the form).
template <typename T>
void LoopShapeTarget(const LoopShapingParams<T>& p, VectorX<T>* num, VectorX<T>* den) {
  ValidateLoopShapingParams(p);
  const T w1 = p.wc / p.k1;
  const T w2 = p.k2 * p.wc;
  T gain = w1;
  for (int i = 0; i < p.n; ++i) gain *= w2;
  const VectorX<T> roll_off = lti::PolyPower(lti::PolyLinear(w2), p.n);
  if (p.m >= 1) {
    *num = lti::PolyPower(lti::PolyLinear(w1), p.m - 1) * gain;
    VectorX<T> integrators = VectorX<T>::Constant(p.m + 1, T(0.0));
    integrators(0) = T(1.0);
    *den = lti::PolyMultiply(integrators, roll_off);
  } else {
    *num = VectorX<T>::Constant(1, gain);
    *den = lti::PolyMultiply(lti::PolyLinear(w1), roll_off);
  }
}

/// K(s) = W(s)·G(s)⁻¹ as coefficient vectors in T, exact common factors s cancelled. Throws
/// InputError if the plant is discrete or zero, or if K would be improper.
template <typename T>
void LoopShapingCompensator(const LoopShapingParams<T>& p, const lti::TransferFunction& plant, VectorX<T>* num,
                            VectorX<T>* den) {
  if (plant.is_discrete()) throw InputError("loop shaping: the design plant must be continuous");
  if ((plant.numerator().array() == 0.0).all()) throw InputError("loop shaping: the design plant is zero");
  VectorX<T> w_num, w_den;
  LoopShapeTarget(p, &w_num, &w_den);
  VectorX<T> k_num = lti::PolyMultiply(w_num, VectorX<T>(plant.denominator().cast<T>()));
  VectorX<T> k_den = lti::PolyMultiply(w_den, VectorX<T>(plant.numerator().cast<T>()));
  if (k_num.size() > k_den.size()) {
    std::ostringstream msg;
    msg << "loop shaping: K = W/G is improper; the plant's relative degree " << plant.relative_degree()
        << " exceeds n + 1 = " << p.n + 1 << " (raise n)";
    throw InputError(msg.str());
  }
  // Exact zeros at s = 0 in both (G⁻¹ = −Ms against W's integrators when Kf = 0).
  Eigen::Index trailing = 0;
  while (trailing + 1 < k_num.size() && ValueOf(k_num(k_num.size() - 1 - trailing)) == 0.0 &&
         ValueOf(k_den(k_den.size() - 1 - trailing)) == 0.0) {
    ++trailing;
  }
  *num = k_num.head(k_num.size() - trailing);
  *den = k_den.head(k_den.size() - trailing);
}

/// W(s) and K(s) in double, for analysis and plots.
lti::TransferFunction LoopShapeTarget(const LoopShapingParams<double>& p);
lti::TransferFunction LoopShapingCompensator(const LoopShapingParams<double>& p, const lti::TransferFunction& plant);

template <typename T>
class LoopShapingController final {
 public:
  /// Designs K for `plant` and discretises it at `sample_time` (seconds, > 0). Throws InputError for
  /// bad parameters, a non-positive sample time, or a plant K cannot be built for (see above).
  LoopShapingController(const LoopShapingParams<T>& p, const lti::TransferFunction& plant, double sample_time)
      : p_(p), plant_(plant), compensator_(lti::TransferFunction::Gain(0.0)) {
    VectorX<T> num, den;
    LoopShapingCompensator(p_, plant_, &num, &den);
    const auto values = [](const VectorX<T>& v) {
      Eigen::VectorXd out(v.size());
      for (Eigen::Index i = 0; i < v.size(); ++i) out(i) = ValueOf(v(i));
      return out;
    };
    compensator_ = lti::TransferFunction(values(num), values(den));
    filter_ = lti::DiscreteFilter<T>(lti::C2dTustin(lti::RealizeControllable<T>(num, den), sample_time));
    // The direction in which e drives u at low frequency: the sign of the lowest-order term of K.
    Eigen::Index i = num.size() - 1, j = den.size() - 1;
    while (i > 0 && ValueOf(num(i)) == 0.0) --i;
    while (j > 0 && ValueOf(den(j)) == 0.0) --j;
    low_frequency_sign_ = (ValueOf(num(i)) > 0.0) == (ValueOf(den(j)) > 0.0) ? 1.0 : -1.0;
  }

  /// One sample on e = reference − measurement: returns the torque command, clamped to ±u_max.
  T Update(const LoopInput<T>& in) {
    const T e = in.reference - in.measurement;
    const T v = filter_.Peek(e);
    const double push = low_frequency_sign_ * ValueOf(e);
    const double limit = ValueOf(p_.u_max);
    const bool winding_up =
        p_.anti_windup && ((ValueOf(v) > limit && push > 0.0) || (ValueOf(v) < -limit && push < 0.0));
    if (!winding_up) filter_.Advance(e);
    return Clamp(v, T(-p_.u_max), p_.u_max);
  }

  /// Back to the zero state.
  void Reset() { filter_.Reset(); }

  const LoopShapingParams<T>& params() const { return p_; }
  double sample_time() const { return filter_.sample_time(); }
  const lti::TransferFunction& plant() const { return plant_; }
  /// K(s), continuous, with the parameter values (derivatives dropped).
  const lti::TransferFunction& compensator() const { return compensator_; }
  /// L(s) = K(s)·G(s) as one polynomial ratio (no cancellation; equal to W wherever evaluated).
  lti::TransferFunction Loop() const { return compensator_ * plant_; }
  const lti::DiscreteFilter<T>& filter() const { return filter_; }

  /// Margins of the continuous design loop L(jω) = K(jω)·G(jω), the thesis's Bode diagrams
  /// (Fig. 5.6a, 5.7a, 10.34, 10.35). K and G are evaluated separately and multiplied, which keeps the
  /// cancellation of G by G⁻¹ exact to rounding.
  lti::StabilityMargins Margins(const lti::MarginOptions& options = {}) const { return MarginsWith(plant_, options); }

  /// Margins of K(jω)·P(jω) for a plant P other than the design plant: the same design against an
  /// actuator lag, another pipe count, or the first-principles model instead of the identified
  /// one. Margins() is MarginsWith(plant()).
  lti::StabilityMargins MarginsWith(const lti::TransferFunction& p, const lti::MarginOptions& options = {}) const {
    if (p.is_discrete()) throw InputError("loop shaping: MarginsWith needs a continuous plant");
    lti::MarginOptions o = WithRange(options, lti::AutomaticFrequencyRange(compensator_ * p));
    return lti::Margins([&](double w) { return compensator_.FrequencyResponseAt(w) * p.FrequencyResponseAt(w); }, o);
  }

  /// Margins of the sampled loop: the Tustin controller Kd(z) times the ZOH-discretised plant, up to
  /// the Nyquist frequency π/h. It shows what the sample time does to the design (Tustin warping,
  /// the hold's half-sample delay). Both factors are evaluated from their state-space forms, which
  /// stay accurate with poles clustered near z = 1.
  lti::StabilityMargins SampledMargins(const lti::MarginOptions& options = {}) const {
    const lti::StateSpace<double> kd = ValuesOf(filter_.system());
    const lti::StateSpace<double> gd = lti::C2dZoh(lti::Realize(plant_), sample_time());
    // Up to Nyquist whatever the continuous corners are: the hold's delay makes the sampled phase
    // cross −180° far above them, where the continuous W only approaches it.
    const double nyquist = M_PI / sample_time();
    lti::MarginOptions o = options;
    if (o.max_frequency == 0.0) o.max_frequency = nyquist;
    if (o.min_frequency == 0.0) o.min_frequency = std::min(lti::AutomaticFrequencyRange(Loop()).first, 1e-3 * nyquist);
    return lti::Margins(
        [&](double w) { return lti::FrequencyResponseAt(kd, w) * lti::FrequencyResponseAt(gd, w); }, o);
  }

  /// Poles of K in the open right half plane (Re s > 0). Nonzero means the design cancels an
  /// unstable plant zero and the loop is not internally stable, whatever the margins say.
  int UnstableCompensatorPoles() const {
    const Eigen::VectorXcd poles = compensator_.Poles();
    int count = 0;
    for (Eigen::Index i = 0; i < poles.size(); ++i) count += poles(i).real() > 1e-12 * std::max(1.0, std::abs(poles(i)));
    return count;
  }

 private:
  static lti::MarginOptions WithRange(lti::MarginOptions o, std::pair<double, double> range) {
    if (o.min_frequency == 0.0) o.min_frequency = range.first;
    if (o.max_frequency == 0.0) o.max_frequency = range.second;
    return o;
  }
  static lti::StateSpace<double> ValuesOf(const lti::StateSpace<T>& sys) {
    lti::StateSpace<double> s;
    s.sample_time = sys.sample_time;
    s.a.resize(sys.a.rows(), sys.a.cols());
    s.b.resize(sys.b.size());
    s.c.resize(sys.c.size());
    for (Eigen::Index i = 0; i < sys.a.rows(); ++i) {
      for (Eigen::Index j = 0; j < sys.a.cols(); ++j) s.a(i, j) = ValueOf(sys.a(i, j));
      s.b(i) = ValueOf(sys.b(i));
      s.c(i) = ValueOf(sys.c(i));
    }
    s.d = ValueOf(sys.d);
    return s;
  }

  LoopShapingParams<T> p_;
  lti::TransferFunction plant_;
  lti::TransferFunction compensator_;
  lti::DiscreteFilter<T> filter_;
  double low_frequency_sign_ = 1.0;
};

static_assert(LoopController<LoopShapingController<double>, double>, "LoopShapingController implements the loop-controller contract (loop_input.h)");
// The double instantiation is compiled once, in lib/src/control/loop_shaping.cc.
extern template class LoopShapingController<double>;

}  // namespace derrick::control
