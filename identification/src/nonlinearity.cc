#include "derrick/identification/nonlinearity.h"

#include <cctype>
#include <charconv>

namespace derrick::identification {
namespace {

struct KindName {
  NonlinearityKind kind;
  const char* name;
  bool sized;
  int min_size, max_size;
};

// The upper limits keep a typo ("pwlinear(1000000)") from becoming a fit that never ends; a degree
// above 20 is numerically meaningless in the monomial basis anyway.
constexpr KindName kKinds[] = {
    {NonlinearityKind::kUnitGain, "unitgain", false, 0, 0},
    {NonlinearityKind::kPiecewiseLinear, "pwlinear", true, 2, 1000},
    {NonlinearityKind::kSigmoidNetwork, "sigmoid", true, 1, 100},
    {NonlinearityKind::kSaturation, "saturation", false, 0, 0},
    {NonlinearityKind::kDeadZone, "deadzone", false, 0, 0},
    {NonlinearityKind::kPolynomial, "poly", true, 1, 20},
};

const KindName& Info(NonlinearityKind kind) {
  for (const KindName& k : kKinds) {
    if (k.kind == kind) return k;
  }
  return kKinds[0];
}

void CheckRange(double lo, double hi, const std::string& where) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw InputError(where + ": the data range must be finite with lo < hi, got [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  }
}

// The range a saturation's or dead zone's limits are kept in by the fit: inside the data, so that
// some samples always reach a limit and its derivative never vanishes (a limit beyond every sample
// is lost for good), yet close enough to the extremes to represent a block that hardly clips.
constexpr double kLimitQuantile = 0.005;

double Quantile(std::vector<double> v, double q) {
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

}  // namespace

std::string ToString(const NonlinearitySpec& spec) {
  const KindName& k = Info(spec.kind);
  return k.sized ? std::string(k.name) + "(" + std::to_string(spec.size) + ")" : std::string(k.name);
}

void ValidateNonlinearitySpec(const NonlinearitySpec& spec, const std::string& where) {
  const KindName& k = Info(spec.kind);
  if (!k.sized && spec.size != 0) throw InputError(where + ": " + k.name + " takes no size, got " + std::to_string(spec.size));
  if (k.sized && (spec.size < k.min_size || spec.size > k.max_size)) {
    throw InputError(where + ": " + k.name + "(N) needs N in " + std::to_string(k.min_size) + ".." +
                     std::to_string(k.max_size) + ", got " + std::to_string(spec.size));
  }
}

NonlinearitySpec ParseNonlinearity(std::string_view text, const std::string& where) {
  std::string s;
  for (char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c))) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  const std::string expected =
      "expected one of unitgain, pwlinear(N), sigmoid(N), saturation, deadzone, poly(N)";
  const size_t open = s.find('(');
  std::string name = s.substr(0, open);
  if (name == "sigmoidnet") name = "sigmoid";
  if (name == "poly1d") name = "poly";
  const KindName* kind = nullptr;
  for (const KindName& k : kKinds) {
    if (name == k.name) kind = &k;
  }
  if (!kind) throw InputError(where + ": unknown nonlinearity '" + std::string(text) + "'; " + expected);
  NonlinearitySpec spec{kind->kind, 0};
  if (open == std::string::npos) {
    if (kind->sized) throw InputError(where + ": '" + std::string(text) + "' needs a size, e.g. " + kind->name + "(10)");
    return spec;
  }
  if (!kind->sized) throw InputError(where + ": " + kind->name + " takes no size, got '" + std::string(text) + "'");
  const size_t close = s.find(')', open);
  if (close == std::string::npos) throw InputError(where + ": '" + std::string(text) + "' lacks the closing parenthesis");
  if (close + 1 != s.size()) {
    throw InputError(where + ": '" + std::string(text) + "' has text after its closing parenthesis, e.g. " + kind->name +
                     "(10)");
  }
  const std::string digits = s.substr(open + 1, close - open - 1);
  int n = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
  if (ec == std::errc::result_out_of_range) {
    throw InputError(where + ": the size in '" + std::string(text) + "' is too large (expected a whole number of a few tens)");
  }
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
    throw InputError(where + ": the size in '" + std::string(text) + "' must be a whole number");
  }
  spec.size = n;
  ValidateNonlinearitySpec(spec, where);
  return spec;
}

int NumParameters(const NonlinearitySpec& spec) {
  switch (spec.kind) {
    case NonlinearityKind::kUnitGain: return 0;
    case NonlinearityKind::kPiecewiseLinear: return spec.size;
    case NonlinearityKind::kSigmoidNetwork: return 2 + 3 * spec.size;
    case NonlinearityKind::kSaturation:
    case NonlinearityKind::kDeadZone: return 2;
    case NonlinearityKind::kPolynomial: return spec.size + 1;
  }
  return 0;
}

bool AbsorbsAffine(NonlinearityKind kind) {
  return kind == NonlinearityKind::kPiecewiseLinear || kind == NonlinearityKind::kSigmoidNetwork ||
         kind == NonlinearityKind::kPolynomial;
}

Nonlinearity Nonlinearity::PiecewiseLinear(std::vector<double> breakpoints) {
  const std::string where = "pwlinear breakpoints";
  if (breakpoints.size() < 2 || breakpoints.size() > 1000) {
    throw InputError(where + ": need 2..1000 breakpoints, got " + std::to_string(breakpoints.size()));
  }
  for (size_t i = 0; i < breakpoints.size(); ++i) {
    if (!std::isfinite(breakpoints[i])) throw InputError(where + ": breakpoint " + std::to_string(i) + " is not finite");
    if (i > 0 && !(breakpoints[i] > breakpoints[i - 1])) {
      throw InputError(where + ": breakpoints must increase strictly (at index " + std::to_string(i) + ")");
    }
  }
  Nonlinearity n;
  n.kind_ = NonlinearityKind::kPiecewiseLinear;
  n.size_ = static_cast<int>(breakpoints.size());
  n.range_lo_ = breakpoints.front();
  n.range_hi_ = breakpoints.back();
  n.inv_width_.resize(breakpoints.size() - 1);
  for (size_t i = 0; i + 1 < breakpoints.size(); ++i) n.inv_width_[i] = 1.0 / (breakpoints[i + 1] - breakpoints[i]);
  // Uniform within round-off: then the segment index is one multiplication instead of a search.
  const double step = (breakpoints.back() - breakpoints.front()) / static_cast<double>(n.size_ - 1);
  n.uniform_ = true;
  for (int i = 0; i < n.size_; ++i) {
    if (std::abs(breakpoints[i] - (breakpoints.front() + i * step)) > 1e-12 * (n.range_hi_ - n.range_lo_)) {
      n.uniform_ = false;
    }
  }
  n.inv_step_ = 1.0 / step;
  n.breakpoints_ = std::move(breakpoints);
  return n;
}

Nonlinearity Nonlinearity::SigmoidNetwork(int units, double range_lo, double range_hi) {
  ValidateNonlinearitySpec({NonlinearityKind::kSigmoidNetwork, units}, "sigmoid network");
  CheckRange(range_lo, range_hi, "sigmoid network");
  Nonlinearity n;
  n.kind_ = NonlinearityKind::kSigmoidNetwork;
  n.size_ = units;
  n.range_lo_ = range_lo;
  n.range_hi_ = range_hi;
  return n;
}

Nonlinearity Nonlinearity::Saturation(double range_lo, double range_hi) {
  CheckRange(range_lo, range_hi, "saturation");
  Nonlinearity n;
  n.kind_ = NonlinearityKind::kSaturation;
  n.range_lo_ = range_lo;
  n.range_hi_ = range_hi;
  return n;
}

Nonlinearity Nonlinearity::DeadZone(double range_lo, double range_hi) {
  CheckRange(range_lo, range_hi, "dead zone");
  Nonlinearity n;
  n.kind_ = NonlinearityKind::kDeadZone;
  n.range_lo_ = range_lo;
  n.range_hi_ = range_hi;
  return n;
}

Nonlinearity Nonlinearity::Polynomial(int degree, double range_lo, double range_hi) {
  ValidateNonlinearitySpec({NonlinearityKind::kPolynomial, degree}, "polynomial");
  CheckRange(range_lo, range_hi, "polynomial");
  Nonlinearity n;
  n.kind_ = NonlinearityKind::kPolynomial;
  n.size_ = degree;
  n.range_lo_ = range_lo;
  n.range_hi_ = range_hi;
  return n;
}

void Nonlinearity::ValidateParameters(const std::vector<double>& params, const std::string& where) const {
  if (static_cast<int>(params.size()) != num_parameters()) {
    throw InputError(where + ": " + ToString(spec()) + " takes " + std::to_string(num_parameters()) +
                     " parameters, got " + std::to_string(params.size()));
  }
  for (size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) throw InputError(where + ": parameter " + std::to_string(i) + " is not finite");
  }
}

NonlinearityStart InitialParameters(NonlinearityKind kind, int n, const std::vector<double>& samples) {
  const NonlinearitySpec spec{kind, n};
  const std::string where = "initial " + ToString(spec);
  ValidateNonlinearitySpec(spec, where);
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i])) throw InputError(where + ": sample " + std::to_string(i) + " is not finite");
  }
  double lo = -1.0, hi = 1.0;
  if (!samples.empty()) {
    const auto [mn, mx] = std::minmax_element(samples.begin(), samples.end());
    lo = *mn;
    hi = *mx;
  }
  const bool needs_span = kind == NonlinearityKind::kPiecewiseLinear || kind == NonlinearityKind::kSigmoidNetwork ||
                          kind == NonlinearityKind::kSaturation;
  if (samples.empty() || !(lo < hi)) {
    if (needs_span) throw InputError(where + ": the samples do not span an interval (all equal, or none)");
    if (!(lo < hi)) {
      lo -= 1.0;
      hi += 1.0;
    }
  }
  NonlinearityStart s;
  switch (kind) {
    case NonlinearityKind::kUnitGain: break;
    case NonlinearityKind::kPiecewiseLinear: {
      std::vector<double> bp(n);
      for (int i = 0; i < n; ++i) bp[i] = i == n - 1 ? hi : lo + (hi - lo) * i / (n - 1);
      s.nonlinearity = Nonlinearity::PiecewiseLinear(bp);
      s.parameters = bp;
      break;
    }
    case NonlinearityKind::kSigmoidNetwork: {
      s.nonlinearity = Nonlinearity::SigmoidNetwork(n, lo, hi);
      s.parameters = {0.0, 1.0};
      const double w = 2.0 * n / (hi - lo);
      for (int k = 0; k < n; ++k) {
        const double centre = lo + (hi - lo) * (k + 0.5) / n;
        s.parameters.insert(s.parameters.end(), {0.0, w, -w * centre});
      }
      break;
    }
    case NonlinearityKind::kSaturation: {
      const double q_lo = Quantile(samples, kLimitQuantile), q_hi = Quantile(samples, 1.0 - kLimitQuantile);
      s.nonlinearity = q_lo < q_hi ? Nonlinearity::Saturation(q_lo, q_hi) : Nonlinearity::Saturation(lo, hi);
      s.parameters = {Quantile(samples, 0.05), Quantile(samples, 0.95)};
      if (!(s.parameters[0] < s.parameters[1])) s.parameters = {lo, hi};  // mostly-constant data
      break;
    }
    case NonlinearityKind::kDeadZone: {
      if (!samples.empty()) {
        const double q_lo = Quantile(samples, kLimitQuantile), q_hi = Quantile(samples, 1.0 - kLimitQuantile);
        if (q_lo < q_hi) {
          lo = q_lo;
          hi = q_hi;
        }
      }
      s.nonlinearity = Nonlinearity::DeadZone(lo, hi);
      const double zero = std::clamp(0.0, lo, hi);
      s.parameters = {zero, zero};
      break;
    }
    case NonlinearityKind::kPolynomial:
      s.nonlinearity = Nonlinearity::Polynomial(n, lo, hi);
      s.parameters.assign(n + 1, 0.0);
      s.parameters[1] = 1.0;
      break;
  }
  return s;
}

bool MapOutputAffine(const Nonlinearity& n, double a, double c, std::vector<double>& p) {
  switch (n.kind()) {
    case NonlinearityKind::kPiecewiseLinear:
      for (double& y : p) y = a * y + c;
      return true;
    case NonlinearityKind::kPolynomial:
      for (double& coefficient : p) coefficient *= a;
      p[0] += c;
      return true;
    case NonlinearityKind::kSigmoidNetwork:
      p[0] = a * p[0] + c;
      p[1] *= a;
      for (int k = 0; k < n.size(); ++k) p[2 + 3 * k] *= a;
      return true;
    default: return a == 1.0 && c == 0.0;
  }
}

bool MapInputAffine(double a, double c, Nonlinearity& n, std::vector<double>& p) {
  if (!std::isfinite(a) || !std::isfinite(c) || a == 0.0) {
    throw InputError("MapInputAffine: the map x -> a*x + c needs a finite a != 0 and a finite c");
  }
  // The range follows the map, so that the gauge, bounds and scales refer to the same inputs.
  const double lo = std::min((n.range_lo() - c) / a, (n.range_hi() - c) / a);
  const double hi = std::max((n.range_lo() - c) / a, (n.range_hi() - c) / a);
  switch (n.kind()) {
    case NonlinearityKind::kPiecewiseLinear: {
      std::vector<double> bp = n.breakpoints();
      for (double& x : bp) x = (x - c) / a;
      if (a < 0.0) {
        std::reverse(bp.begin(), bp.end());
        std::reverse(p.begin(), p.end());
      }
      n = Nonlinearity::PiecewiseLinear(std::move(bp));
      return true;
    }
    case NonlinearityKind::kPolynomial: {
      // Σ_j c_j (a x + c)^j = Σ_k x^k Σ_{j≥k} c_j·C(j,k)·a^k·c^(j−k).
      const int d = n.size();
      std::vector<double> q(d + 1, 0.0);
      for (int j = 0; j <= d; ++j) {
        double binomial = 1.0;  // C(j, k), updated along k
        for (int k = 0; k <= j; ++k) {
          q[k] += p[j] * binomial * std::pow(a, k) * std::pow(c, j - k);
          binomial = binomial * (j - k) / (k + 1);
        }
      }
      p = q;
      n = Nonlinearity::Polynomial(d, lo, hi);
      return true;
    }
    case NonlinearityKind::kSigmoidNetwork:
      p[0] += p[1] * c;
      p[1] *= a;
      for (int k = 0; k < n.size(); ++k) {
        double* unit = p.data() + 2 + 3 * k;
        unit[2] += unit[1] * c;
        unit[1] *= a;
      }
      n = Nonlinearity::SigmoidNetwork(n.size(), lo, hi);
      return true;
    case NonlinearityKind::kDeadZone:
      if (a != 1.0) return false;
      p[0] -= c;
      p[1] -= c;
      n = Nonlinearity::DeadZone(lo, hi);
      return true;
    default: return a == 1.0 && c == 0.0;
  }
}

}  // namespace derrick::identification
