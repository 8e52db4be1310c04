#include "derrick/identification/nonlinear_fit.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <exception>
#include <limits>
#include <memory>
#include <random>
#include <thread>

#include <Eigen/Dense>

#include "derrick/solvers/least_squares_tuner.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

using Experiments = std::vector<std::vector<double>>;

// A start's poles are kept this far inside the unit circle when they have to be moved: a pole on
// the circle makes the free-run response a random walk, and LM would start from a useless model.
constexpr double kMaxStartPoleRadius = 0.995;
// Perturbation of the multi-start, relative to each parameter's scale (and absolute on pole radii
// and angles): large enough to leave a local minimum's basin, small enough to stay in the region
// the data describe.
constexpr double kPerturbation = 0.15;
// Above this many Jacobian entries the normal equations replace the dense QR: at 100 000 × 22 the
// QR took 4× as long per iteration (41 ms against 10 ms), and with Ceres's Jacobi scaling the
// normal equations are accurate enough for the few tens of parameters these models have. Below
// it, both are cheap and QR is the more accurate.
constexpr double kNormalEquationsAbove = 2e5;

// ---------------------------------------------------------------------------------------------
// Data.

void ValidateData(const Experiments& u, const Experiments& y, int init) {
  if (u.empty()) throw InputError("nonlinear fit: no experiment");
  if (u.size() != y.size()) {
    throw InputError("nonlinear fit: " + std::to_string(u.size()) + " input and " + std::to_string(y.size()) +
                     " output experiments; they must pair up");
  }
  for (size_t e = 0; e < u.size(); ++e) {
    const std::string where = "nonlinear fit: experiment " + std::to_string(e);
    if (u[e].size() != y[e].size()) {
      throw InputError(where + ": input has " + std::to_string(u[e].size()) + " samples, output " +
                       std::to_string(y[e].size()));
    }
    if (static_cast<int>(u[e].size()) <= init) {
      throw InputError(where + ": " + std::to_string(u[e].size()) + " samples, not more than init_samples = " +
                       std::to_string(init));
    }
    if (u[e].size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw InputError(where + ": too many samples");
    for (size_t t = 0; t < u[e].size(); ++t) {
      if (!std::isfinite(u[e][t]) || !std::isfinite(y[e][t])) {
        throw InputError(where + ": sample " + std::to_string(t) + " is not finite");
      }
    }
  }
}

std::vector<double> Concatenate(const Experiments& x) {
  std::vector<double> all;
  for (const auto& e : x) all.insert(all.end(), e.begin(), e.end());
  return all;
}

std::vector<double> SimulateLinear(const OeOrders& o, const std::vector<double>& theta, const std::vector<double>& v) {
  std::vector<double> x(v.size());
  SimulateOe(o, theta.data(), v.data(), static_cast<int>(v.size()), x.data());
  return x;
}

// y ≈ a·x + c by least squares over the fitted samples of every experiment.
std::pair<double, double> FitAffine(const Experiments& x, const Experiments& y, int init) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t e = 0; e < x.size(); ++e) {
    for (size_t t = init; t < x[e].size(); ++t) {
      n += 1;
      sx += x[e][t];
      sy += y[e][t];
      sxx += x[e][t] * x[e][t];
      sxy += x[e][t] * y[e][t];
    }
  }
  const double var = sxx - sx * sx / n;
  if (!(var > 1e-300)) return {1.0, 0.0};
  const double a = (sxy - sx * sy / n) / var;
  return {a, (sy - a * sx) / n};
}

// ---------------------------------------------------------------------------------------------
// Poles: the roots of z^nf + f1·z^(nf−1) + … + f_nf, the eigenvalues of its companion matrix.

std::vector<std::complex<double>> Poles(const double* f, int nf) {
  if (nf == 0) return {};
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(nf, nf);
  for (int i = 0; i < nf; ++i) c(0, i) = -f[i];
  for (int i = 1; i < nf; ++i) c(i, i - 1) = 1.0;
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(c, false).eigenvalues();
  return {ev.data(), ev.data() + nf};
}

bool PolesInsideUnitCircle(const double* f, int nf) {
  for (const auto& p : Poles(f, nf)) {
    if (!(std::abs(p) < 1.0)) return false;  // also rejects NaN
  }
  return true;
}

// f1 … f_nf of Π (z − p_k); the imaginary parts cancel for conjugate pairs.
std::vector<double> FromPoles(const std::vector<std::complex<double>>& poles) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& p : poles) {
    c.push_back(0.0);
    for (size_t i = c.size() - 1; i > 0; --i) c[i] -= p * c[i - 1];
  }
  std::vector<double> f;
  for (size_t i = 1; i < c.size(); ++i) f.push_back(c[i].real());
  return f;
}

// Moves roots on or outside the unit circle to 1/r (the same magnitude response up to a gain),
// within kMaxStartPoleRadius.
void ReflectIntoUnitCircle(double* f, int nf) {
  if (PolesInsideUnitCircle(f, nf) && nf > 0) return;
  std::vector<std::complex<double>> poles = Poles(f, nf);
  for (auto& p : poles) {
    const double r = std::abs(p);
    if (!std::isfinite(r)) {
      p = 0.0;
    } else if (r >= 1.0) {
      p = std::polar(std::min(1.0 / r, kMaxStartPoleRadius), std::arg(p));
    }
  }
  const std::vector<double> g = FromPoles(poles);
  std::copy(g.begin(), g.end(), f);
}

// Uniform on [−1, 1) from mt19937's raw output, which the standard specifies exactly (the
// distributions are implementation-defined), so a seed means the same starts everywhere.
class Uniform final {
 public:
  Uniform(unsigned seed, int start) {
    std::seed_seq seq{seed, static_cast<unsigned>(start)};
    gen_.seed(seq);
  }
  double operator()() { return 2.0 * (static_cast<double>(gen_()) / 4294967296.0) - 1.0; }

 private:
  std::mt19937 gen_;
};

// Each pole moves by up to `delta` in radius and angle (real poles along the axis), staying inside
// the circle halfway between its radius and 1.
void PerturbPoles(double* f, int nf, double delta, Uniform& rng) {
  if (nf == 0) return;
  std::vector<std::complex<double>> poles = Poles(f, nf), moved;
  for (const auto& p : poles) {
    const double r = std::abs(p), limit = 0.5 * (1.0 + std::min(r, kMaxStartPoleRadius));
    if (std::abs(p.imag()) <= 1e-12 * std::max(1.0, r)) {
      moved.emplace_back(std::clamp(p.real() + 0.5 * delta * rng(), -limit, limit), 0.0);
    } else if (p.imag() > 0.0) {
      const std::complex<double> q = std::polar(std::clamp(r + 0.5 * delta * rng(), 0.0, limit), std::arg(p) + delta * rng());
      moved.push_back(q);
      moved.push_back(std::conj(q));
    }
  }
  if (static_cast<int>(moved.size()) != nf) return;  // a conjugate pair the solver split: leave F
  const std::vector<double> g = FromPoles(moved);
  std::copy(g.begin(), g.end(), f);
}

// ---------------------------------------------------------------------------------------------
// ARX start: y(t) + Σ f_i·y(t−i) = Σ b_j·v(t−nk−j+1) + c, by least squares (QR).

std::vector<double> FitArxStart(const Experiments& v, const Experiments& y, const OeOrders& o, int init) {
  const int first = std::max({init, o.nf, o.nk + o.nb - 1});
  const int cols = o.nb + o.nf + 1;
  int rows = 0;
  for (const auto& e : v) rows += std::max(0, static_cast<int>(e.size()) - first);
  if (rows < 2 * cols) {
    throw InputError("nonlinear fit: too few samples for the ARX start of the linear block (" + std::to_string(rows) +
                     " regression rows for " + std::to_string(cols) + " unknowns); give an initial linear block");
  }
  Eigen::MatrixXd a(rows, cols);
  Eigen::VectorXd rhs(rows);
  int row = 0;
  for (size_t e = 0; e < v.size(); ++e) {
    for (int t = first; t < static_cast<int>(v[e].size()); ++t, ++row) {
      for (int j = 0; j < o.nb; ++j) a(row, j) = v[e][t - o.nk - j];
      for (int i = 1; i <= o.nf; ++i) a(row, o.nb + i - 1) = -y[e][t - i];
      a(row, cols - 1) = 1.0;
      rhs(row) = y[e][t];
    }
  }
  const Eigen::VectorXd x = a.colPivHouseholderQr().solve(rhs);
  std::vector<double> theta(x.data(), x.data() + o.nb + o.nf);
  for (double p : theta) {
    if (!std::isfinite(p)) throw InputError("nonlinear fit: the ARX start is singular (is the input exciting?)");
  }
  return theta;
}

// ---------------------------------------------------------------------------------------------
// The free parameters: the packed θ of a model minus what the gauge or freeze_linear fixes.

class Parameterization final {
 public:
  void AddNonlinear(const Nonlinearity& n, bool unit_slope) {
    Block b;
    b.linear = false;
    b.nonlinearity = &n;
    b.unit_slope = unit_slope && AbsorbsAffine(n.kind());
    b.full_size = n.num_parameters();
    b.free_size = b.full_size;
    if (b.unit_slope) b.free_size -= 1;  // see ExpandUnitSlope
    Add(b);
  }

  void AddLinear(const OeOrders& o, bool unit_gain, bool frozen, const std::vector<double>& theta) {
    Block b;
    b.linear = true;
    b.orders = o;
    b.unit_gain = unit_gain && !frozen;
    b.frozen = frozen;
    b.frozen_theta = theta;
    b.full_size = o.num_parameters();
    b.free_size = frozen ? 0 : b.full_size - (b.unit_gain ? 1 : 0);
    Add(b);
  }

  int num_free() const { return num_free_; }
  int num_full() const { return num_full_; }

  template <typename T>
  void Expand(const T* free, T* full) const {
    for (const Block& b : blocks_) {
      const T* in = free + b.free_offset;
      T* out = full + b.full_offset;
      if (b.linear) {
        ExpandLinear(b, in, out);
      } else if (!b.unit_slope) {
        std::copy(in, in + b.full_size, out);
      } else {
        ExpandUnitSlope(*b.nonlinearity, in, out);
      }
    }
  }

  // The free entries of a full vector (derived entries dropped), for parameters and scales alike.
  std::vector<double> Compress(const std::vector<double>& full) const {
    std::vector<double> free;
    for (const Block& b : blocks_) {
      const double* in = full.data() + b.full_offset;
      if (b.linear) {
        if (b.frozen) continue;
        const OeOrders& o = b.orders;
        free.insert(free.end(), in, in + o.nb - (b.unit_gain ? 1 : 0));
        free.insert(free.end(), in + o.nb, in + o.nb + o.nf);
      } else if (!b.unit_slope) {
        free.insert(free.end(), in, in + b.full_size);
      } else {
        const int derived = DerivedIndex(*b.nonlinearity);
        for (int i = 0; i < b.full_size; ++i) {
          if (i != derived) free.push_back(in[i]);
        }
      }
    }
    return free;
  }

  // Stability of every estimated denominator (the frozen ones are the caller's).
  template <typename T>
  bool Stable(const T* free) const {
    double f[64];
    for (const Block& b : blocks_) {
      if (!b.linear || b.frozen) continue;
      const int first = b.free_offset + b.orders.nb - (b.unit_gain ? 1 : 0);
      for (int i = 0; i < b.orders.nf; ++i) f[i] = ValueOf(free[first + i]);
      if (!PolesInsideUnitCircle(f, b.orders.nf)) return false;
    }
    return true;
  }

  // Replaces the poles of each estimated denominator in `free` with perturbed ones, and the other
  // free entries by delta·scale·U(−1, 1).
  void Perturb(std::vector<double>& free, const std::vector<double>& scales, double delta, Uniform& rng) const {
    for (const Block& b : blocks_) {
      if (b.linear && b.frozen) continue;
      int pole_begin = -1;
      if (b.linear) pole_begin = b.free_offset + b.orders.nb - (b.unit_gain ? 1 : 0);
      for (int i = b.free_offset; i < b.free_offset + b.free_size; ++i) {
        if (pole_begin >= 0 && i >= pole_begin) break;
        free[i] += delta * scales[i] * rng();
      }
      if (pole_begin >= 0) PerturbPoles(free.data() + pole_begin, b.orders.nf, delta, rng);
    }
  }

 private:
  struct Block {
    bool linear = false;
    const Nonlinearity* nonlinearity = nullptr;
    bool unit_slope = false;
    OeOrders orders;
    bool unit_gain = false, frozen = false;
    std::vector<double> frozen_theta;
    int full_offset = 0, full_size = 0, free_offset = 0, free_size = 0;
  };

  void Add(Block b) {
    b.full_offset = num_full_;
    b.free_offset = num_free_;
    num_full_ += b.full_size;
    num_free_ += b.free_size;
    blocks_.push_back(std::move(b));
  }

  template <typename T>
  static void ExpandLinear(const Block& b, const T* in, T* out) {
    const OeOrders& o = b.orders;
    if (b.frozen) {
      for (int i = 0; i < b.full_size; ++i) out[i] = T(b.frozen_theta[i]);
      return;
    }
    if (!b.unit_gain) {
      std::copy(in, in + b.full_size, out);
      return;
    }
    // b_nb = F(1) − Σ_{j<nb} b_j, so that B(1)/F(1) = 1.
    const T* f = in + o.nb - 1;
    T last(1.0);
    for (int i = 0; i < o.nf; ++i) {
      out[o.nb + i] = f[i];
      last += f[i];
    }
    for (int j = 0; j < o.nb - 1; ++j) {
      out[j] = in[j];
      last -= in[j];
    }
    out[o.nb - 1] = last;
  }

  // The parameter that the unit mean slope determines: pwlinear's last y-value, poly's c_1,
  // sigmoid's linear term l.
  static int DerivedIndex(const Nonlinearity& n) {
    return n.kind() == NonlinearityKind::kPiecewiseLinear ? n.num_parameters() - 1 : 1;
  }

  // (f(hi) − f(lo))/(hi − lo) = 1, solved for the derived parameter. f is linear in it, with
  // coefficient 1 (pwlinear's y_N at hi, and not at lo) or x (poly's c_1, sigmoid's l), so
  // evaluating f with it set to 0 gives the rest.
  template <typename T>
  static void ExpandUnitSlope(const Nonlinearity& n, const T* in, T* out) {
    const double lo = n.range_lo(), hi = n.range_hi();
    const int size = n.num_parameters(), derived = DerivedIndex(n);
    for (int i = 0, j = 0; i < size; ++i) out[i] = i == derived ? T(0.0) : in[j++];
    const T rest = (n.Evaluate(out, hi) - n.Evaluate(out, lo)) / (hi - lo);
    if (n.kind() == NonlinearityKind::kPiecewiseLinear) {
      out[derived] = (T(1.0) - rest) * (hi - lo);  // y_N enters f(hi) with weight 1
    } else {
      out[derived] = T(1.0) - rest;
    }
  }

  std::vector<Block> blocks_;
  int num_full_ = 0, num_free_ = 0;
};

// Typical magnitudes of a nonlinearity's parameters: the optimiser's scale, and the size of a
// multi-start perturbation.
std::vector<double> NonlinearScales(const Nonlinearity& n, const std::vector<double>& p) {
  const double lo = n.range_lo(), hi = n.range_hi(), half = 0.5 * (hi - lo);
  const double in = std::max({std::abs(lo), std::abs(hi), 1e-12});
  std::vector<double> s(p.size(), 1.0);
  if (p.empty()) return s;
  const double y_lo = n.Evaluate(p.data(), lo), y_hi = n.Evaluate(p.data(), hi);
  const double out = std::max({std::abs(y_lo), std::abs(y_hi), 0.5 * std::abs(y_hi - y_lo), 1e-12});
  switch (n.kind()) {
    case NonlinearityKind::kPiecewiseLinear: {
      const auto [mn, mx] = std::minmax_element(p.begin(), p.end());
      std::fill(s.begin(), s.end(), std::max(0.5 * (*mx - *mn), 1e-3 * out));
      break;
    }
    case NonlinearityKind::kSaturation:
    case NonlinearityKind::kDeadZone: std::fill(s.begin(), s.end(), half); break;
    case NonlinearityKind::kPolynomial:
      for (size_t j = 0; j < p.size(); ++j) s[j] = std::max(std::abs(p[j]), out / std::pow(in, j));
      break;
    case NonlinearityKind::kSigmoidNetwork:
      s[0] = out;
      s[1] = std::max(std::abs(p[1]), out / half);
      for (int k = 0; k < n.size(); ++k) {
        s[2 + 3 * k] = out;
        s[3 + 3 * k] = std::max(std::abs(p[3 + 3 * k]), 1.0 / half);
        s[4 + 3 * k] = std::max(std::abs(p[4 + 3 * k]), 1.0);
      }
      break;
    case NonlinearityKind::kUnitGain: break;
  }
  return s;
}

std::vector<double> LinearScales(const OeOrders& o, const std::vector<double>& theta) {
  double b_max = 1e-6;
  for (int j = 0; j < o.nb; ++j) b_max = std::max(b_max, std::abs(theta[j]));
  std::vector<double> s(theta.size(), 0.5);  // f: coefficients of a monic polynomial with roots in the circle
  for (int j = 0; j < o.nb; ++j) s[j] = std::max(std::abs(theta[j]), 0.1 * b_max);
  return s;
}

// Per entry of the packed θ: the optimiser's scale and bounds.
struct FullLayout {
  std::vector<double> scales, lower, upper;
  void Append(const std::vector<double>& s, const std::vector<double>& lo, const std::vector<double>& hi) {
    scales.insert(scales.end(), s.begin(), s.end());
    lower.insert(lower.end(), lo.begin(), lo.end());
    upper.insert(upper.end(), hi.begin(), hi.end());
  }
  void AppendLinear(const OeOrders& o, const std::vector<double>& theta) {
    Append(LinearScales(o, theta), std::vector<double>(theta.size(), -1e300), std::vector<double>(theta.size(), 1e300));
  }
  // A saturation's or dead zone's limit outside the data it sees has a zero derivative (no sample
  // reaches it), so a limit that strays there is lost for good: keep them within the data range.
  void AppendNonlinear(const Nonlinearity& n, const std::vector<double>& p) {
    std::vector<double> lo(p.size(), -1e300), hi(p.size(), 1e300);
    if (n.kind() == NonlinearityKind::kSaturation || n.kind() == NonlinearityKind::kDeadZone) {
      lo.assign(2, n.range_lo());
      hi.assign(2, n.range_hi());
    }
    Append(NonlinearScales(n, p), lo, hi);
  }
};

void CheckStable(const OeOrders& o, const std::vector<double>& theta, const std::string& what) {
  if (!PolesInsideUnitCircle(theta.data() + o.nb, o.nf)) {
    throw InputError("nonlinear fit: " + what + " has a root of F on or outside the unit circle");
  }
}

// ---------------------------------------------------------------------------------------------
// The residual of one experiment, r = y − ŷ over t ≥ init, for double and Jet.

template <typename T>
void SimulateBlocks(const HammersteinWienerModel& m, const T* theta, const double* u, int n, T* y, int skip,
                    const T* state) {
  SimulateHammersteinWiener(m, theta, u, n, y, skip, state);
}
template <typename T>
void SimulateBlocks(const WienerHammersteinModel& m, const T* theta, const double* u, int n, T* y, int skip,
                    const T* state) {
  SimulateWienerHammerstein(m, theta, u, n, y, skip, state);
}

// The optimiser's vector is [the free model parameters | each experiment's initial state…]; this
// experiment's state starts at state_index (−1: from rest).
template <class Model>
class ExperimentResidual final {
 public:
  ExperimentResidual(const Model& structure, const Parameterization& param, const std::vector<double>& u,
                     const std::vector<double>& y, int init, int state_index)
      : structure_(&structure),
        param_(&param),
        u_(u.data()),
        y_(y.data()),
        n_(static_cast<int>(u.size())),
        init_(init),
        state_index_(state_index) {}

  template <typename T>
  bool operator()(const T* free, T* r) const {
    // An unstable denominator is not a model: Ceres rejects the step and shrinks the trust region.
    if (!param_->Stable(free)) return false;
    std::vector<T> full(param_->num_full());
    param_->Expand(free, full.data());
    SimulateBlocks(*structure_, full.data(), u_, n_, r, init_, state_index_ >= 0 ? free + state_index_ : nullptr);
    for (int i = 0; i < n_ - init_; ++i) r[i] = y_[init_ + i] - r[i];
    return true;
  }

 private:
  const Model* structure_;
  const Parameterization* param_;
  const double* u_;
  const double* y_;
  int n_, init_, state_index_;
};

template <class Model>
double FitPercentOf(const Model& m, const std::vector<double>& u, const std::vector<double>& y, int init,
                    const std::vector<double>& state) {
  const std::vector<double> y_hat = Simulate(m, u, state);
  double mean = 0.0;
  for (size_t t = init; t < y.size(); ++t) mean += y[t];
  mean /= static_cast<double>(y.size() - init);
  double err = 0.0, var = 0.0;
  for (size_t t = init; t < y.size(); ++t) {
    err += (y[t] - y_hat[t]) * (y[t] - y_hat[t]);
    var += (y[t] - mean) * (y[t] - mean);
  }
  return 100.0 * (1.0 - std::sqrt(err / std::max(var, 1e-300)));
}

// Multi-start LM from `start` (a model in the gauge `param` assumes; its parameters define the
// start), over the free parameters of `param`.
template <class Model>
NonlinearFit<Model> RunStarts(const Model& start, const Parameterization& param, const FullLayout& layout,
                              const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  const auto clock_start = std::chrono::steady_clock::now();
  const int init = options.init_samples;
  using Residual = solvers::ResidualModelOf<ExperimentResidual<Model>>;
  const int nx = options.estimate_initial_state ? InitialStateSize(start) : 0;
  const int num_unknowns = param.num_free() + static_cast<int>(u.size()) * nx;
  std::vector<std::unique_ptr<Residual>> residuals;
  int total_residuals = 0;
  for (size_t e = 0; e < u.size(); ++e) {
    const int m = static_cast<int>(u[e].size()) - init;
    const int state_index = nx > 0 ? param.num_free() + static_cast<int>(e) * nx : -1;
    residuals.push_back(std::make_unique<Residual>(
        ExperimentResidual<Model>(start, param, u[e], y[e], init, state_index), num_unknowns, m));
    total_residuals += m;
  }
  std::vector<double> free0 = param.Compress(PackParameters(start));
  std::vector<double> scales = param.Compress(layout.scales);
  std::vector<double> lower = param.Compress(layout.lower), upper = param.Compress(layout.upper);
  // The states start at rest, scaled by the level of the output they explain (they enter the
  // linear blocks, whose gains the gauge keeps near the output's scale).
  for (size_t e = 0; e < u.size(); ++e) {
    double level = 0.0;
    for (double v : y[e]) level = std::max(level, std::abs(v));
    for (int i = 0; i < nx; ++i) {
      free0.push_back(0.0);
      scales.push_back(level > 0.0 ? level : 1.0);
      lower.push_back(-1e300);
      upper.push_back(1e300);
    }
  }
  const auto clamp_to_bounds = [&](std::vector<double>& z) {
    for (size_t i = 0; i < z.size(); ++i) z[i] = std::clamp(z[i], lower[i], upper[i]);
  };

  NonlinearFit<Model> fit;
  fit.model = start;
  std::vector<double> best_free = free0;
  double best_cost = std::numeric_limits<double>::infinity();

  auto start_simulates = [&](const std::vector<double>& z) {
    if (!param.Stable(z.data())) return false;
    for (const auto& r : residuals) {
      std::vector<double> out(r->num_residuals());
      if (!r->Evaluate(z.data(), out.data())) return false;
    }
    return true;
  };

  // Nothing to estimate (unit gains around a frozen linear block): the start is the result.
  const int starts = num_unknowns == 0 ? 0 : options.starts;
  // One start, self-contained: its perturbation depends on (seed, s) only, so starts may run in
  // any order or at once and give the same results.
  struct Outcome {
    NonlinearFitStart record;
    std::vector<double> free;
    bool solved = false;
  };
  const auto run_start = [&](int s, int threads) {
    Outcome out;
    std::vector<double> z = free0;
    clamp_to_bounds(z);
    if (s > 0) {
      Uniform rng(options.seed, s);
      // Halve the perturbation until the start can be simulated (a perturbed saturation or
      // pwlinear block can make a marginal model blow up); give up on this start after 8 halvings.
      double delta = kPerturbation;
      bool ok = false;
      for (int attempt = 0; attempt < 8 && !ok; ++attempt, delta *= 0.5) {
        z = free0;
        param.Perturb(z, scales, delta, rng);
        clamp_to_bounds(z);
        ok = start_simulates(z);
      }
      if (!ok) {
        out.record.termination = "no simulable perturbation of the start";
        return out;
      }
    } else if (!start_simulates(z)) {
      throw InputError("nonlinear fit: the start cannot be simulated (non-finite output or unstable F)");
    }

    solvers::LeastSquaresProblem problem;
    solvers::GainSet set{"theta", {}};
    for (int i = 0; i < num_unknowns; ++i) {
      set.parameters.push_back({"p" + std::to_string(i), z[i], lower[i], upper[i], scales[i]});
    }
    problem.gain_sets.push_back(std::move(set));
    for (size_t e = 0; e < residuals.size(); ++e) {
      problem.blocks.push_back({"experiment " + std::to_string(e), residuals[e].get(), 0, 1.0});
    }
    solvers::LeastSquaresOptions o;
    o.threads = threads;
    o.max_iterations = options.max_iterations;
    o.method = options.method;
    o.optimality_tolerance = options.optimality_tolerance;
    // Tighter than the tuner's defaults: the cost of a fit sits on a noise floor, and the last
    // relative decreases of 1e-6 … 1e-8 still move weakly identified parameters (offsets) visibly.
    o.function_tolerance = 1e-8;
    o.parameter_tolerance = 1e-8;
    o.gradient_tolerance = 1e-12;
    o.linear_solver = static_cast<double>(total_residuals) * param.num_free() > kNormalEquationsAbove
                          ? solvers::LinearSolver::kDenseNormalCholesky
                          : solvers::LinearSolver::kDenseQr;
    const solvers::LeastSquaresResult r = solvers::SolveLeastSquares(problem, o);
    out.record.initial_cost = r.initial_cost;
    out.record.final_cost = r.final_cost;
    out.record.iterations = r.iterations;
    out.record.status = r.status;
    out.record.termination = r.termination;
    out.record.wall_s = r.wall_s;
    out.record.evaluation_s = r.evaluation_s;
    out.record.linear_solver_s = r.linear_solver_s;
    // LM never accepts an unstable step (the residual refuses it), so this guards only against a
    // solver that returns a point it did not evaluate.
    out.record.stable = param.Stable(r.parameters[0].data());
    out.free = r.parameters[0];
    out.solved = true;
    return out;
  };

  // Starts run side by side when there are threads for it: a start parallelises only its Jacobian's
  // Jet passes, while its residual evaluations and linear solves are serial, so whole starts on
  // separate threads scale better. Leftover threads go to the passes.
  std::vector<Outcome> outcomes(starts);
  const int concurrent = std::max(1, std::min(options.threads, starts));
  const int threads_per_start = std::max(1, options.threads / concurrent);
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(concurrent);
  const auto worker = [&](int w) {
    try {
      for (int s = next++; s < starts; s = next++) outcomes[s] = run_start(s, threads_per_start);
    } catch (...) {
      errors[w] = std::current_exception();
      next = starts;  // stop handing out starts
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < concurrent; ++w) pool.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }

  for (int s = 0; s < starts; ++s) {
    const Outcome& o = outcomes[s];
    fit.starts.push_back(o.record);
    // Strictly better only: ties keep the lower start, so the choice does not depend on timing.
    if (o.solved && o.record.stable && std::isfinite(o.record.final_cost) && o.record.final_cost < best_cost) {
      best_cost = o.record.final_cost;
      best_free = o.free;
      fit.best_start = s;
      fit.status = o.record.status;
      fit.termination = o.record.termination;
      fit.iterations = o.record.iterations;
    }
  }

  std::vector<double> full(param.num_full());
  param.Expand(best_free.data(), full.data());
  UnpackParameters(full, fit.model);
  fit.initial_states.assign(u.size(), {});
  for (size_t e = 0; e < u.size() && nx > 0; ++e) {
    const auto begin = best_free.begin() + param.num_free() + static_cast<int>(e) * nx;
    fit.initial_states[e].assign(begin, begin + nx);
  }
  if (!std::isfinite(best_cost)) {
    fit.status = starts == 0 ? SolverStatus::kConverged : SolverStatus::kFailed;
    fit.termination = starts == 0 ? "no free parameters; the model is the start"
                                  : "every start failed or ended unstable; the model is the start";
    best_cost = 0.0;
    for (size_t e = 0; e < u.size(); ++e) {
      const std::vector<double> y_hat = Simulate(fit.model, u[e]);
      for (size_t t = init; t < y_hat.size(); ++t) best_cost += (y[e][t] - y_hat[t]) * (y[e][t] - y_hat[t]);
    }
  }
  fit.cost = best_cost;
  for (size_t e = 0; e < u.size(); ++e) {
    fit.fit_percent.push_back(FitPercentOf(fit.model, u[e], y[e], init, fit.initial_states[e]));
  }
  fit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return fit;
}

// ---------------------------------------------------------------------------------------------
// Hammerstein–Wiener.

HammersteinWienerFit RefineHammersteinWiener(HammersteinWienerModel m, const Experiments& u, const Experiments& y,
                                             const NonlinearFitOptions& options) {
  const HammersteinWienerGauge gauge = GaugeFor(m, options.freeze_linear);
  ApplyGauge(gauge, m);
  if (!options.freeze_linear) CheckStable(m.orders, m.oe_params, "the start's linear block");
  Parameterization param;
  // `param` and the residuals point into `m` (its nonlinearities, its structure): it must outlive
  // RunStarts, which is why RunStarts takes it by reference and returns copies.
  param.AddNonlinear(m.input, gauge.unit_input_slope);
  param.AddLinear(m.orders, gauge.unit_linear_gain, options.freeze_linear, m.oe_params);
  param.AddNonlinear(m.output, false);
  FullLayout layout;
  layout.AppendNonlinear(m.input, m.input_params);
  layout.AppendLinear(m.orders, m.oe_params);
  layout.AppendNonlinear(m.output, m.output_params);
  return RunStarts(m, param, layout, u, y, options);
}

std::vector<double> OeTheta(const OeModel& model, const OeOrders& orders, const std::string& what) {
  if (model.orders.nb != orders.nb || model.orders.nf != orders.nf || model.orders.nk != orders.nk ||
      static_cast<int>(model.b.size()) != orders.nb || static_cast<int>(model.f.size()) != orders.nf) {
    throw InputError("nonlinear fit: " + what + " does not have the orders of the spec");
  }
  std::vector<double> theta = model.Parameters();
  for (double p : theta) {
    if (!std::isfinite(p)) throw InputError("nonlinear fit: " + what + " has a non-finite parameter");
  }
  return theta;
}

Experiments MapEach(const Experiments& x, const auto& f) {
  Experiments out;
  for (const auto& e : x) out.push_back(f(e));
  return out;
}

}  // namespace

void ValidateNonlinearFitOptions(const NonlinearFitOptions& o) {
  if (o.init_samples < 0) throw InputError("nonlinear fit: init_samples must be >= 0");
  if (o.max_iterations < 1) throw InputError("nonlinear fit: max_iterations must be >= 1");
  if (o.starts < 1) throw InputError("nonlinear fit: starts must be >= 1");
  if (o.threads < 1) throw InputError("nonlinear fit: threads must be >= 1");
}

HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerModel& initial, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateHammersteinWienerModel(initial, "nonlinear fit: initial model");
  return RefineHammersteinWiener(initial, u, y, options);
}

HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerSpec& spec, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateNonlinearitySpec(spec.input, "nonlinear fit: input nonlinearity");
  ValidateNonlinearitySpec(spec.output, "nonlinear fit: output nonlinearity");
  ValidateOeOrders(spec.orders, "nonlinear fit: linear block");
  if (options.freeze_linear && !spec.initial_linear) {
    throw InputError("nonlinear fit: freeze_linear needs spec.initial_linear");
  }
  const int init = options.init_samples;
  const OeOrders& o = spec.orders;
  const HammersteinWienerGauge gauge = GaugeFor(spec.input.kind, spec.output.kind, options.freeze_linear);

  HammersteinWienerModel m;
  m.orders = o;
  m.sample_time = spec.sample_time;
  NonlinearityStart f = InitialParameters(spec.input, Concatenate(u));
  m.input = f.nonlinearity;
  m.input_params = f.parameters;
  const auto apply_f = [&](const std::vector<double>& ue) {
    std::vector<double> v(ue.size());
    for (size_t t = 0; t < ue.size(); ++t) v[t] = m.input.Evaluate(m.input_params.data(), ue[t]);
    return v;
  };
  const Experiments v = MapEach(u, apply_f);

  m.oe_params = spec.initial_linear ? OeTheta(*spec.initial_linear, o, "initial_linear") : FitArxStart(v, y, o, init);
  if (options.freeze_linear) {
    CheckStable(o, m.oe_params, "the frozen linear block");
  } else {
    ReflectIntoUnitCircle(m.oe_params.data() + o.nb, o.nf);
  }
  if (gauge.unit_linear_gain) {
    const double k = OeStaticGain(o, m.oe_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the linear start has a zero static gain (the data show no linear "
                       "input-output relation, e.g. an even nonlinearity); give spec.initial_linear");
    }
    for (int j = 0; j < o.nb; ++j) m.oe_params[j] /= k;
  }
  const double linear_gain = OeStaticGain(o, m.oe_params.data());
  const auto apply_linear = [&](const std::vector<double>& ve) { return SimulateLinear(o, m.oe_params, ve); };
  Experiments x = MapEach(v, apply_linear);

  // The output's gain and offset, y ≈ a·x + c, go to the block that can carry them.
  const auto [a, c] = FitAffine(x, y, init);
  const NonlinearitySpec& out = spec.output;
  if (AbsorbsAffine(out.kind)) {
    NonlinearityStart g = InitialParameters(out, Concatenate(x));
    MapOutputAffine(g.nonlinearity, a, c, g.parameters);
    m.output = g.nonlinearity;
    m.output_params = g.parameters;
  } else {
    if (AbsorbsAffine(spec.input.kind)) {
      // x = B/F·(a·f + c') = a·x + c'·B(1)/F(1).
      MapOutputAffine(m.input, a, std::isfinite(linear_gain) && linear_gain != 0.0 ? c / linear_gain : 0.0,
                      m.input_params);
    } else if (!options.freeze_linear) {
      for (int j = 0; j < o.nb; ++j) m.oe_params[j] *= a;  // no offset anywhere: it stays unexplained
    }
    x = MapEach(MapEach(u, apply_f), apply_linear);
    NonlinearityStart g = InitialParameters(out, Concatenate(x));
    m.output = g.nonlinearity;
    m.output_params = g.parameters;
  }
  return RefineHammersteinWiener(m, u, y, options);
}

// ---------------------------------------------------------------------------------------------
// Wiener–Hammerstein.

namespace {

WienerHammersteinFit RefineWienerHammerstein(WienerHammersteinModel m, const Experiments& u, const Experiments& y,
                                             const NonlinearFitOptions& options) {
  const WienerHammersteinGauge gauge = GaugeFor(m, options.freeze_linear);
  ApplyGauge(gauge, m);
  if (!options.freeze_linear) {
    CheckStable(m.first_orders, m.first_params, "the start's first linear block");
    CheckStable(m.second_orders, m.second_params, "the start's second linear block");
  }
  Parameterization param;
  param.AddLinear(m.first_orders, gauge.unit_first_gain, options.freeze_linear, m.first_params);
  param.AddNonlinear(m.nonlinearity, false);
  param.AddLinear(m.second_orders, gauge.unit_second_gain, options.freeze_linear, m.second_params);
  FullLayout layout;
  layout.AppendLinear(m.first_orders, m.first_params);
  layout.AppendNonlinear(m.nonlinearity, m.nonlinearity_params);
  layout.AppendLinear(m.second_orders, m.second_params);
  return RunStarts(m, param, layout, u, y, options);
}

}  // namespace

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinModel& initial, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateWienerHammersteinModel(initial, "nonlinear fit: initial model");
  return RefineWienerHammerstein(initial, u, y, options);
}

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinSpec& spec, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateOeOrders(spec.first_orders, "nonlinear fit: first linear block");
  ValidateOeOrders(spec.second_orders, "nonlinear fit: second linear block");
  ValidateNonlinearitySpec(spec.nonlinearity, "nonlinear fit: nonlinearity");
  if (spec.initial_first.has_value() != spec.initial_second.has_value()) {
    throw InputError("nonlinear fit: give both initial linear blocks of a Wiener-Hammerstein model, or neither");
  }
  if (options.freeze_linear && !spec.initial_first) {
    throw InputError("nonlinear fit: freeze_linear needs spec.initial_first and spec.initial_second");
  }
  const int init = options.init_samples;
  const OeOrders &o1 = spec.first_orders, &o2 = spec.second_orders;
  const WienerHammersteinGauge gauge = GaugeFor(spec.nonlinearity.kind, options.freeze_linear);

  WienerHammersteinModel m;
  m.first_orders = o1;
  m.second_orders = o2;
  m.sample_time = spec.sample_time;
  if (spec.initial_first) {
    m.first_params = OeTheta(*spec.initial_first, o1, "initial_first");
    m.second_params = OeTheta(*spec.initial_second, o2, "initial_second");
  } else {
    // The whole linear behaviour, with both delays, in the first block; the second a pure delay.
    OeOrders arx = o1;
    arx.nk = o1.nk + o2.nk;
    m.first_params = FitArxStart(u, y, arx, init);
    m.second_params.assign(o2.num_parameters(), 0.0);
    m.second_params[0] = 1.0;
  }
  if (options.freeze_linear) {
    CheckStable(o1, m.first_params, "the frozen first linear block");
    CheckStable(o2, m.second_params, "the frozen second linear block");
  } else {
    ReflectIntoUnitCircle(m.first_params.data() + o1.nb, o1.nf);
    ReflectIntoUnitCircle(m.second_params.data() + o2.nb, o2.nf);
  }
  // Without an input map on h (unit gain, and saturation and dead zone by homogeneity), the first
  // block's gain goes to the second.
  const bool through = !AbsorbsAffine(spec.nonlinearity.kind);
  if (gauge.unit_first_gain) {
    const double k = OeStaticGain(o1, m.first_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the first linear block's start has a zero static gain; give initial blocks");
    }
    for (int j = 0; j < o1.nb; ++j) m.first_params[j] /= k;
    if (through) {
      for (int j = 0; j < o2.nb; ++j) m.second_params[j] *= k;
    }
  }
  if (gauge.unit_second_gain) {
    const double k = OeStaticGain(o2, m.second_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the second linear block's start has a zero static gain; give initial blocks");
    }
    for (int j = 0; j < o2.nb; ++j) m.second_params[j] /= k;
  }
  const Experiments x1 = MapEach(u, [&](const std::vector<double>& ue) { return SimulateLinear(o1, m.first_params, ue); });
  NonlinearityStart h = InitialParameters(spec.nonlinearity, Concatenate(x1));
  m.nonlinearity = h.nonlinearity;
  m.nonlinearity_params = h.parameters;
  const Experiments w = MapEach(x1, [&](const std::vector<double>& xe) {
    std::vector<double> v(xe.size());
    for (size_t t = 0; t < xe.size(); ++t) v[t] = m.nonlinearity.Evaluate(m.nonlinearity_params.data(), xe[t]);
    return SimulateLinear(o2, m.second_params, v);
  });
  const auto [a, c] = FitAffine(w, y, init);
  const double k2 = OeStaticGain(o2, m.second_params.data());
  if (AbsorbsAffine(spec.nonlinearity.kind)) {
    MapOutputAffine(m.nonlinearity, a, std::isfinite(k2) && k2 != 0.0 ? c / k2 : 0.0, m.nonlinearity_params);
  } else if (!options.freeze_linear) {
    for (int j = 0; j < o2.nb; ++j) m.second_params[j] *= a;  // no offset anywhere: it stays unexplained
  }
  return RefineWienerHammerstein(m, u, y, options);
}

}  // namespace derrick::identification
