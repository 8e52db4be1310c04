#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::identification {

/// The static nonlinearities of MATLAB's nlhw estimators, as the blocks of Hammerstein–Wiener and
/// Wiener–Hammerstein models. Each is a fixed structure (a kind, a size, and for piecewise-linear the
/// breakpoint positions) plus a parameter vector that the fit estimates:
///
///   kind            text            parameters (in this order)                     count
///   unit gain       "unitgain"      none: y = x                                     0
///   piecewise lin.  "pwlinear(N)"   y-values at N fixed breakpoints x_1 < … < x_N   N
///   sigmoid network "sigmoid(N)"    c, l, then per unit (a_i, w_i, b_i):            2 + 3N
///                                   y = c + l·x + Σ a_i·σ(w_i·x + b_i), σ(z) = 1/(1+e^−z)
///   saturation      "saturation"    lo, hi: y = min(max(x, lo), hi)                 2
///   dead zone       "deadzone"      lo, hi: y = max(x − hi, 0) + min(x − lo, 0)     2
///   polynomial      "poly(N)"       c_0 … c_N: y = Σ c_j·x^j                        N + 1
///
/// Piecewise-linear interpolates between breakpoints and extrapolates linearly with the first and
/// last segments. Its breakpoints are not parameters (MATLAB also moves them): fixing them keeps the
/// model linear in its parameters and the per-sample cost to one segment lookup, which is O(1) for
/// uniform breakpoints (the ones InitialParameters makes) and a binary search otherwise.
///
/// Saturation and dead zone are written with min/max so that they stay continuous in every argument
/// even when an optimiser crosses lo over hi (saturation then outputs hi; the dead zone becomes a
/// band of slope 2). Their derivative with respect to a limit is zero when no sample reaches it.
///
/// Use:
///
///   const NonlinearitySpec spec = ParseNonlinearity("pwlinear(10)", "job.toml: input_nonlinearity");
///   NonlinearityStart start = InitialParameters(spec, u);        // breakpoints over u, y ≈ x
///   double y = start.nonlinearity.Evaluate(start.parameters.data(), 0.3);
///   // In a residual functor, with T = double or ceres::Jet:
///   T y = nonlinearity.Evaluate(params /* const T* */, x /* T or double */);
///
/// Evaluate is const, allocation-free and reentrant. It does not check the parameter count:
/// params must hold num_parameters() values (ValidateParameters checks, outside the hot loop).
enum class NonlinearityKind { kUnitGain, kPiecewiseLinear, kSigmoidNetwork, kSaturation, kDeadZone, kPolynomial };

/// A nonlinearity's kind and size, as written in job files and summaries.
struct NonlinearitySpec {
  NonlinearityKind kind = NonlinearityKind::kUnitGain;
  int size = 0;  ///< breakpoints (pwlinear, 2…1000), units (sigmoid, 1…100) or degree (poly, 1…20); else 0
  friend bool operator==(const NonlinearitySpec&, const NonlinearitySpec&) = default;
};

/// "pwlinear(10)", "sigmoid(8)", "saturation", "deadzone", "poly(3)", "unitgain".
std::string ToString(const NonlinearitySpec& spec);

/// Parses the text form above (surrounding blanks and letter case ignored; MATLAB's "sigmoidnet(N)"
/// and "poly1d(N)" are accepted as aliases). Throws InputError, prefixed by `where`, for an unknown
/// name, a missing, malformed or out-of-range N, or an N given to a kind that takes none.
NonlinearitySpec ParseNonlinearity(std::string_view text, const std::string& where = "nonlinearity");

/// Throws InputError unless spec.size is in the range its kind allows (see NonlinearitySpec).
void ValidateNonlinearitySpec(const NonlinearitySpec& spec, const std::string& where);

/// The number of parameters of a nonlinearity of this kind and size.
int NumParameters(const NonlinearitySpec& spec);

/// True for the kinds that can represent a·N(x) + c and N(a·x + c) of any of their members
/// (pwlinear, sigmoid, poly; pwlinear exactly for the output map, and for the input map by moving
/// its breakpoints). Gain and offset of a neighbouring linear block are then not identifiable
/// separately: see the gauges in hammerstein_wiener.h and wiener_hammerstein.h.
bool AbsorbsAffine(NonlinearityKind kind);

class Nonlinearity final {
 public:
  /// Unit gain.
  Nonlinearity() = default;

  static Nonlinearity UnitGain() { return Nonlinearity(); }
  /// Breakpoints: at least 2, finite and strictly increasing (InputError otherwise).
  static Nonlinearity PiecewiseLinear(std::vector<double> breakpoints);
  /// [range_lo, range_hi] is the span of the data the block was built for: the fit normalises a
  /// block's mean slope over it to remove a gauge freedom, bounds saturation and dead-zone limits to
  /// it, and takes parameter scales from it. It does not change what Evaluate computes. Throws
  /// InputError unless range_lo < range_hi, both finite.
  static Nonlinearity SigmoidNetwork(int units, double range_lo, double range_hi);
  static Nonlinearity Saturation(double range_lo = -1.0, double range_hi = 1.0);
  static Nonlinearity DeadZone(double range_lo = -1.0, double range_hi = 1.0);
  static Nonlinearity Polynomial(int degree, double range_lo = -1.0, double range_hi = 1.0);

  NonlinearityKind kind() const { return kind_; }
  int size() const { return size_; }
  NonlinearitySpec spec() const { return {kind_, size_}; }
  int num_parameters() const { return NumParameters(spec()); }
  /// Piecewise-linear only (empty otherwise).
  const std::vector<double>& breakpoints() const { return breakpoints_; }
  double range_lo() const { return range_lo_; }
  double range_hi() const { return range_hi_; }

  /// Throws InputError (prefixed by `where`) unless params has num_parameters() finite values.
  void ValidateParameters(const std::vector<double>& params, const std::string& where) const;

  /// y = N(x) with the parameters `params` (num_parameters() values). T is the parameters' scalar
  /// (double or ceres::Jet), X the input's: T, or double when the input is data (cheaper for a Jet).
  template <typename T, typename X>
  T Evaluate(const T* params, const X& x) const {
    switch (kind_) {
      case NonlinearityKind::kUnitGain: return T(x);
      case NonlinearityKind::kPiecewiseLinear: return EvaluatePiecewiseLinear(params, x);
      case NonlinearityKind::kSigmoidNetwork: return EvaluateSigmoidNetwork(params, x);
      case NonlinearityKind::kSaturation: return Min(Max(T(x), params[0]), params[1]);
      case NonlinearityKind::kDeadZone: {
        const T xt(x);
        return Max(T(xt - params[1]), T(0.0)) + Min(T(xt - params[0]), T(0.0));
      }
      case NonlinearityKind::kPolynomial: {
        T y = params[size_];
        for (int j = size_ - 1; j >= 0; --j) y = y * x + params[j];
        return y;
      }
    }
    return T(x);
  }

  /// Logistic function, evaluated on the side where exp cannot overflow (a Jet's derivative would
  /// otherwise become inf·0 = NaN for large |z|).
  template <typename T>
  static T Sigmoid(const T& z) {
    using std::exp;
    if (ValueOf(z) >= 0.0) return T(1.0) / (T(1.0) + exp(-z));
    const T e = exp(z);
    return e / (T(1.0) + e);
  }

 private:
  template <typename T, typename X>
  T EvaluatePiecewiseLinear(const T* y, const X& x) const {
    const double xv = ValueOf(x);
    const int last = size_ - 2;  // index of the last segment
    int i;
    if (uniform_) {
      const double s = (xv - breakpoints_.front()) * inv_step_;
      // Written so that NaN lands in a valid segment (the residual check then rejects it).
      i = s >= 1.0 ? (s < last ? static_cast<int>(s) : last) : 0;
    } else {
      i = static_cast<int>(std::upper_bound(breakpoints_.begin() + 1, breakpoints_.end() - 1, xv) -
                           breakpoints_.begin()) - 1;
    }
    const auto s = (x - breakpoints_[i]) * inv_width_[i];  // X: double for data, T otherwise
    return y[i] + (y[i + 1] - y[i]) * s;
  }

  template <typename T, typename X>
  T EvaluateSigmoidNetwork(const T* p, const X& x) const {
    T y = p[0] + p[1] * x;
    for (int k = 0; k < size_; ++k) {
      const T* unit = p + 2 + 3 * k;
      y += unit[0] * Sigmoid(T(unit[1] * x + unit[2]));
    }
    return y;
  }

  NonlinearityKind kind_ = NonlinearityKind::kUnitGain;
  int size_ = 0;
  double range_lo_ = -1.0, range_hi_ = 1.0;
  std::vector<double> breakpoints_, inv_width_;
  bool uniform_ = false;
  double inv_step_ = 0.0;
};

/// A nonlinearity fitted to a data range with parameters that make it the identity, y ≈ x.
struct NonlinearityStart {
  Nonlinearity nonlinearity;
  std::vector<double> parameters;
};

/// The start of a fit: the structure built on `data_range_samples` (the signal that will enter the
/// block; order does not matter) and parameters that make the block (close to) the identity:
/// - pwlinear(N): N uniform breakpoints from min to max of the samples, y_i = x_i (exact identity);
/// - sigmoid(N): c = 0, l = 1, a_i = 0 (exact identity), unit centres −b_i/w_i spread uniformly over
///   the range with slopes w_i = 2N/(max − min), so that the units tile the range once a_i moves;
/// - saturation: lo, hi at the 5 % and 95 % quantiles. Not at the extremes, on purpose: a limit that
///   no sample reaches has a zero derivative, and the fit could never move it. So y = x for 90 % of
///   the samples only;
/// - deadzone: lo = hi = 0 (exact identity, and both limits have non-zero derivatives), or the end
///   of the range nearest to 0 when 0 lies outside it;
/// - poly(N): c_1 = 1, others 0; unitgain: no parameters.
/// The range (range_lo/hi) is min and max of the samples, except for saturation and dead zone,
/// where it is the 0.5 % and 99.5 % quantiles: the fit keeps their limits inside it (see
/// nonlinear_fit.h). Poly, dead zone and unit gain accept empty samples (range [−1, 1]). Throws InputError for a bad size, non-finite samples, or samples that do
/// not span an interval when the kind needs one (pwlinear, sigmoid, saturation).
NonlinearityStart InitialParameters(NonlinearityKind kind, int n, const std::vector<double>& data_range_samples);
inline NonlinearityStart InitialParameters(const NonlinearitySpec& spec, const std::vector<double>& samples) {
  return InitialParameters(spec.kind, spec.size, samples);
}

/// Rewrites params so that the block computes a·N(x) + c instead of N(x). Returns false, leaving
/// params unchanged, when the kind cannot represent that (saturation, dead zone, unit gain, unless
/// a = 1 and c = 0).
bool MapOutputAffine(const Nonlinearity& n, double a, double c, std::vector<double>& params);

/// Rewrites (n, params) so that the block computes N(a·x + c) instead of N(x), exactly: pwlinear
/// moves its breakpoints to (x_i − c)/a (reversed when a < 0), poly expands the binomials, sigmoid
/// rescales w, b and l; a dead zone can take a shift (a = 1). Returns false, leaving both unchanged,
/// when the kind cannot represent it. Throws InputError when a is 0 or a, c are not finite.
bool MapInputAffine(double a, double c, Nonlinearity& n, std::vector<double>& params);

}  // namespace derrick::identification
