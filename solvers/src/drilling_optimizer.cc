#include "derrick/solvers/drilling_optimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>

#include <ceres/jet.h>
#include <IpIpoptApplication.hpp>

#include "ipopt_application.h"
#include <IpTNLP.hpp>
#include <nlopt.hpp>

#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "derrick/solvers/second_order_jet.h"

namespace derrick::solvers {
namespace {

using Jet = ceres::Jet<double, 4>;
using Jet2 = SecondOrderJet<4>;  // exact Hessians of the local functions
constexpr double kInf = 1e20;     // Ipopt's "no bound" (≥ 1e19)

// The constraints every interval may have, in this order; only the enabled ones enter the NLP.
enum Constraint { kWear = 0, kTorque, kPower, kStick, kConstraintCount };
const char* ConstraintName(int c) {
  switch (c) {
    case kWear: return "wear";
    case kTorque: return "max_torque";
    case kPower: return "max_drawworks_power";
    default: return "stick_slip";
  }
}

// Nmin(W) of the safe-region table, linear between points, held beyond them.
template <typename T>
T MinSpeed(const DrillingLimits& l, const T& w) {
  const auto& x = l.stick_slip_wob;
  const auto& y = l.stick_slip_min_speed;
  if (w <= T(x.front())) return T(y.front());
  for (size_t k = 1; k < x.size(); ++k) {
    if (w <= T(x[k])) return T(y[k - 1]) + (w - x[k - 1]) * ((y[k] - y[k - 1]) / (x[k] - x[k - 1]));
  }
  return T(y.back());
}

// The formulation: which global variable each local slot of an interval reads.
class Formulation final {
 public:
  explicit Formulation(const DrillingProblem& p)
      : p_(p), bit_run_(p.objective == DrillingObjective::kMinCostPerFoot && p.intervals.size() == 1) {
    enabled_[kWear] = !bit_run_;
    enabled_[kTorque] = p.limits.max_torque > 0.0;
    enabled_[kPower] = p.limits.max_drawworks_power > 0.0;
    enabled_[kStick] = !p.limits.stick_slip_wob.empty();
    for (int c = 0; c < kConstraintCount; ++c) per_interval_ += enabled_[c] ? 1 : 0;
    total_footage_ = 0.0;
    for (const DrillingInterval& iv : p.intervals) total_footage_ += iv.footage;
  }

  bool bit_run() const { return bit_run_; }
  int intervals() const { return static_cast<int>(p_.intervals.size()); }
  int num_variables() const { return bit_run_ ? 2 : 3 * intervals(); }
  int num_constraints() const { return per_interval_ * intervals(); }
  bool enabled(int c) const { return enabled_[c]; }
  double total_footage() const { return total_footage_; }

  // Global index of local slot s of interval i (s = 0: W, 1: N, 2: previous wear, 3: wear), or −1
  // for a constant (the initial wear, or the unused wear slots of the bit run).
  int Global(int i, int s) const {
    if (bit_run_) return s < 2 ? s : -1;
    if (s == 0) return 3 * i;
    if (s == 1) return 3 * i + 1;
    if (s == 2) return i == 0 ? -1 : 3 * i - 1;
    return 3 * i + 2;
  }
  double Constant(int s) const { return s == 2 ? p_.initial_wear : 0.0; }

  // Objective contribution and the four constraint values of interval i at local v.
  template <typename T>
  void Local(int i, const T* v, T* objective, T* g) const {
    using std::pow;
    const DrillingInterval& iv = p_.intervals[static_cast<size_t>(i)];
    model::BitConditions<T> x = {v[0], v[1], v[2]};
    x.depth = iv.conditions.depth;
    x.bit_diameter = iv.conditions.bit_diameter;
    x.pore_gradient = iv.conditions.pore_gradient;
    x.ecd = iv.conditions.ecd;
    x.jet_force = iv.conditions.jet_force;
    const T rop = model::BourgoyneYoungRop(iv.coefficients, p_.normals, x);
    const double rb = 0.5 * iv.conditions.bit_diameter;
    g[kTorque] = std::numbers::pi * rb * rb * iv.rock_stiffness * rop / v[1] + p_.limits.string_damping * v[1];
    g[kPower] = (p_.limits.hook_load - v[0]) * rop;
    g[kStick] = enabled_[kStick] ? v[1] - MinSpeed(p_.limits, v[0]) : T(0.0);
    if (bit_run_) {
      *objective = model::CostPerMetre(p_.costs, model::BitRunAt(iv.coefficients, p_.normals, p_.wear, x));
      g[kWear] = T(0.0);
      return;
    }
    const T time = iv.footage / rop;
    const T w_per_d = v[0] / units::kKiloPoundForce / (iv.conditions.bit_diameter / units::kInch);
    const T rate = model::ToothWearRate(p_.wear, w_per_d, T(v[1] / units::kRpm)) / units::kHour;
    g[kWear] = v[3] - v[2] - time * rate / (1.0 + p_.wear.h2 * v[2]);
    *objective = p_.objective == DrillingObjective::kMaxRop ? time
                                                            : time * (p_.costs.rig_rate / units::kHour / total_footage_);
  }

  // The local vector of interval i as scalar T from the global x (constants for the −1 slots).
  template <typename T>
  void Gather(int i, const double* x, T* v, bool seed) const {
    for (int s = 0; s < 4; ++s) {
      const int gidx = Global(i, s);
      v[s] = T(gidx >= 0 ? x[gidx] : Constant(s));
      if (seed && gidx >= 0) SeedSlot(v[s], s);
    }
  }

  double ConstantObjective() const {
    if (bit_run_ || p_.objective == DrillingObjective::kMaxRop) return 0.0;
    return (p_.costs.bit_cost + p_.costs.rig_rate * p_.costs.trip_time_h) / total_footage_;
  }

  void Bounds(std::vector<double>& lo, std::vector<double>& hi) const {
    const int n = num_variables();
    lo.assign(n, 0.0);
    hi.assign(n, 0.0);
    for (int i = 0; i < intervals(); ++i) {
      const DrillingInterval& iv = p_.intervals[static_cast<size_t>(i)];
      const double d_in = iv.conditions.bit_diameter / units::kInch;
      // The wear rate has a pole at (W/d)max and f5 vanishes at the threshold: stay inside.
      const double w_lo = std::max(p_.limits.min_wob, (p_.normals.threshold_klb_in + 1e-6) * d_in * units::kKiloPoundForce);
      const double w_hi = std::min(p_.limits.max_wob, 0.999 * p_.wear.max_wob_per_diameter * d_in * units::kKiloPoundForce);
      const double n_lo = std::max(p_.limits.min_rotary_speed, 1e-3), n_hi = p_.limits.max_rotary_speed;
      const int iw = Global(i, 0), in = Global(i, 1), ih = Global(i, 3);
      lo[iw] = w_lo, hi[iw] = w_hi;
      lo[in] = n_lo, hi[in] = n_hi;
      if (ih >= 0) lo[ih] = p_.initial_wear, hi[ih] = p_.wear.final_wear;
    }
  }

  void ConstraintBounds(std::vector<double>& lo, std::vector<double>& hi) const {
    lo.clear();
    hi.clear();
    for (int i = 0; i < intervals(); ++i) {
      for (int c = 0; c < kConstraintCount; ++c) {
        if (!enabled_[c]) continue;
        switch (c) {
          case kWear: lo.push_back(0.0), hi.push_back(0.0); break;
          case kTorque: lo.push_back(-kInf), hi.push_back(p_.limits.max_torque); break;
          case kPower: lo.push_back(-kInf), hi.push_back(p_.limits.max_drawworks_power); break;
          default: lo.push_back(0.0), hi.push_back(kInf); break;
        }
      }
    }
  }

  const DrillingProblem& problem() const { return p_; }

 private:
  static void SeedSlot(Jet& v, int s) { v.v[s] = 1.0; }
  static void SeedSlot(Jet2& v, int s) { v.g(s) = 1.0; }
  static void SeedSlot(double&, int) {}

  const DrillingProblem& p_;
  bool bit_run_;
  bool enabled_[kConstraintCount] = {};
  int per_interval_ = 0;
  double total_footage_ = 0.0;
};

// The objective and constraints with first and second derivatives, assembled from the intervals.
class Evaluator final {
 public:
  explicit Evaluator(const Formulation& f) : f_(f) {
    // Jacobian pattern: each enabled constraint of interval i on its non-constant local slots.
    int row = 0;
    for (int i = 0; i < f.intervals(); ++i) {
      for (int c = 0; c < kConstraintCount; ++c) {
        if (!f.enabled(c)) continue;
        for (int s = 0; s < 4; ++s) {
          if (f.Global(i, s) >= 0) jac_.push_back({row, f.Global(i, s), i, c, s});
        }
        ++row;
      }
      // Hessian pattern: lower triangle of every pair of slots, shared between intervals.
      for (int s = 0; s < 4; ++s) {
        for (int t = 0; t <= s; ++t) {
          const int a = f.Global(i, s), b = f.Global(i, t);
          if (a < 0 || b < 0) continue;
          const std::pair<int, int> key{std::max(a, b), std::min(a, b)};
          if (!hess_index_.count(key)) {
            hess_index_[key] = static_cast<int>(hess_.size());
            hess_.push_back(key);
          }
        }
      }
    }
  }

  double Objective(const double* x) const {
    double sum = f_.ConstantObjective();
    for (int i = 0; i < f_.intervals(); ++i) {
      double v[4], o, g[kConstraintCount];
      f_.Gather(i, x, v, false);
      f_.Local(i, v, &o, g);
      sum += o;
    }
    return sum;
  }

  void Gradient(const double* x, double* grad) const {
    std::fill(grad, grad + f_.num_variables(), 0.0);
    for (int i = 0; i < f_.intervals(); ++i) {
      Jet v[4], o, g[kConstraintCount];
      f_.Gather(i, x, v, true);
      f_.Local(i, v, &o, g);
      for (int s = 0; s < 4; ++s) {
        if (f_.Global(i, s) >= 0) grad[f_.Global(i, s)] += o.v[s];
      }
    }
  }

  void Constraints(const double* x, double* out) const {
    int row = 0;
    for (int i = 0; i < f_.intervals(); ++i) {
      double v[4], o, g[kConstraintCount];
      f_.Gather(i, x, v, false);
      f_.Local(i, v, &o, g);
      for (int c = 0; c < kConstraintCount; ++c) {
        if (f_.enabled(c)) out[row++] = g[c];
      }
    }
  }

  struct JacEntry {
    int row, col, interval, constraint, slot;
  };
  const std::vector<JacEntry>& jacobian_pattern() const { return jac_; }
  const std::vector<std::pair<int, int>>& hessian_pattern() const { return hess_; }

  void Jacobian(const double* x, double* values) const {
    int last = -1;
    Jet g[kConstraintCount];
    for (size_t k = 0; k < jac_.size(); ++k) {
      const JacEntry& e = jac_[k];
      if (e.interval != last) {
        Jet v[4], o;
        f_.Gather(e.interval, x, v, true);
        f_.Local(e.interval, v, &o, g);
        last = e.interval;
      }
      values[k] = g[e.constraint].v[e.slot];
    }
  }

  // Lower triangle of σ·∇²f + Σ λ·∇²g.
  void Hessian(const double* x, double sigma, const double* lambda, double* values) const {
    std::fill(values, values + hess_.size(), 0.0);
    int row = 0;
    for (int i = 0; i < f_.intervals(); ++i) {
      Jet2 v[4], o, g[kConstraintCount];
      f_.Gather(i, x, v, true);
      f_.Local(i, v, &o, g);
      double weight[kConstraintCount] = {};
      for (int c = 0; c < kConstraintCount; ++c) {
        if (f_.enabled(c)) weight[c] = lambda ? lambda[row++] : 0.0;
      }
      for (int s = 0; s < 4; ++s) {
        for (int t = 0; t <= s; ++t) {
          const int a = f_.Global(i, s), b = f_.Global(i, t);
          if (a < 0 || b < 0) continue;
          double h = sigma * o.h(s, t);
          for (int c = 0; c < kConstraintCount; ++c) h += weight[c] * g[c].h(s, t);
          values[hess_index_.at({std::max(a, b), std::min(a, b)})] += h;
        }
      }
    }
  }

 private:
  const Formulation& f_;
  std::vector<JacEntry> jac_;
  std::vector<std::pair<int, int>> hess_;
  std::map<std::pair<int, int>, int> hess_index_;
};

// A feasible-looking start: mid-range W and N, the wear chained forward from them.
std::vector<double> StartingPoint(const Formulation& f, const std::vector<double>& lo, const std::vector<double>& hi) {
  std::vector<double> x(f.num_variables());
  for (int i = 0; i < f.intervals(); ++i) {
    x[f.Global(i, 0)] = lo[f.Global(i, 0)] + 0.5 * (hi[f.Global(i, 0)] - lo[f.Global(i, 0)]);
    x[f.Global(i, 1)] = lo[f.Global(i, 1)] + 0.5 * (hi[f.Global(i, 1)] - lo[f.Global(i, 1)]);
    if (f.bit_run()) continue;
    double v[4], o, g[kConstraintCount];
    x[f.Global(i, 3)] = 0.0;
    f.Gather(i, x.data(), v, false);
    v[3] = 0.0;
    f.Local(i, v, &o, g);
    // g[kWear] = h − h_prev − Δh at h = 0, so h = h_prev + Δh = −g, clamped into the bounds.
    x[f.Global(i, 3)] = std::clamp(-g[kWear], lo[f.Global(i, 3)], hi[f.Global(i, 3)]);
  }
  return x;
}

class DrillingNlp final : public Ipopt::TNLP {
 public:
  DrillingNlp(const Formulation& f, const Evaluator& e) : f_(f), e_(e) {
    f.Bounds(lo_, hi_);
    f.ConstraintBounds(g_lo_, g_hi_);
  }
  std::vector<double> x;  ///< the final iterate
  int iterations = 0;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = f_.num_variables();
    m = f_.num_constraints();
    nnz_jac = static_cast<Ipopt::Index>(e_.jacobian_pattern().size());
    nnz_h = static_cast<Ipopt::Index>(e_.hessian_pattern().size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    std::copy(lo_.begin(), lo_.begin() + n, xl);
    std::copy(hi_.begin(), hi_.begin() + n, xu);
    std::copy(g_lo_.begin(), g_lo_.begin() + m, gl);
    std::copy(g_hi_.begin(), g_hi_.begin() + m, gu);
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x0, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    const std::vector<double> s = StartingPoint(f_, lo_, hi_);
    std::copy(s.begin(), s.end(), x0);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj) override {
    obj = e_.Objective(x);
    return std::isfinite(obj);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    e_.Gradient(x, grad);
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    e_.Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    if (!values) {
      for (size_t k = 0; k < e_.jacobian_pattern().size(); ++k) {
        rows[k] = e_.jacobian_pattern()[k].row;
        cols[k] = e_.jacobian_pattern()[k].col;
      }
      return true;
    }
    e_.Jacobian(x, values);
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number sigma, Ipopt::Index, const Ipopt::Number* lambda,
              bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (!values) {
      for (size_t k = 0; k < e_.hessian_pattern().size(); ++k) {
        rows[k] = e_.hessian_pattern()[k].first;
        cols[k] = e_.hessian_pattern()[k].second;
      }
      return true;
    }
    e_.Hessian(x, sigma, lambda, values);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* xs, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x.assign(xs, xs + n);
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations = iter;
    return true;
  }

 private:
  const Formulation& f_;
  const Evaluator& e_;
  std::vector<double> lo_, hi_, g_lo_, g_hi_;
};

DrillingStatus RunIpopt(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x,
                        int& iterations, std::string& message) {
  Ipopt::SmartPtr<DrillingNlp> nlp = new DrillingNlp(f, e);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = MakeIpoptApplication();
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetStringValue("hessian_approximation", "exact");
  const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(nlp);
  x = nlp->x;
  iterations = nlp->iterations;
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level: message = "Ipopt: solved"; return DrillingStatus::kOptimal;
    case Ipopt::Infeasible_Problem_Detected:
      message = "Ipopt: the limits admit no feasible point (locally infeasible)";
      return DrillingStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded: message = "Ipopt: iteration limit"; return DrillingStatus::kIterationLimit;
    default: message = "Ipopt: return status " + std::to_string(static_cast<int>(s)); return DrillingStatus::kFailed;
  }
}

// NLopt's SLSQP on the same functions, for the cross-check.
DrillingStatus RunSlsqp(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x,
                        int& iterations, std::string& message) {
  std::vector<double> lo, hi, g_lo, g_hi;
  f.Bounds(lo, hi);
  f.ConstraintBounds(g_lo, g_hi);
  const int n = f.num_variables(), m = f.num_constraints();
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  struct Context {
    const Evaluator* e;
    int evaluations = 0;
  } ctx{&e};
  opt.set_min_objective(
      [](unsigned, const double* x, double* grad, void* data) {
        auto* c = static_cast<Context*>(data);
        ++c->evaluations;
        if (grad) c->e->Gradient(x, grad);
        return c->e->Objective(x);
      },
      &ctx);
  // All constraints as one vector function: equalities (wear) and the two-sided rest as ≤ 0.
  std::vector<int> eq_rows, in_rows;
  std::vector<double> in_sign, in_bound;
  for (int r = 0; r < m; ++r) {
    if (g_lo[r] == g_hi[r]) {
      eq_rows.push_back(r);
    } else if (g_hi[r] < kInf) {
      in_rows.push_back(r), in_sign.push_back(1.0), in_bound.push_back(g_hi[r]);
    } else {
      in_rows.push_back(r), in_sign.push_back(-1.0), in_bound.push_back(g_lo[r]);
    }
  }
  struct VectorContext {
    const Evaluator* e;
    const std::vector<int>* rows;
    const std::vector<double>* sign;
    const std::vector<double>* bound;
    int n, m;
  };
  const auto vector_constraint = [](unsigned count, double* result, unsigned, const double* x, double* grad,
                                    void* data) {
    const auto* c = static_cast<VectorContext*>(data);
    std::vector<double> g(static_cast<size_t>(c->m)), jac(c->e->jacobian_pattern().size());
    c->e->Constraints(x, g.data());
    if (grad) {
      std::fill(grad, grad + count * static_cast<unsigned>(c->n), 0.0);
      c->e->Jacobian(x, jac.data());
    }
    std::vector<int> where(static_cast<size_t>(c->m), -1);
    for (unsigned k = 0; k < count; ++k) where[static_cast<size_t>((*c->rows)[k])] = static_cast<int>(k);
    for (unsigned k = 0; k < count; ++k) {
      const double s = c->sign ? (*c->sign)[k] : 1.0, b = c->bound ? (*c->bound)[k] : 0.0;
      result[k] = s * (g[static_cast<size_t>((*c->rows)[k])] - b);
    }
    if (grad) {
      for (size_t j = 0; j < jac.size(); ++j) {
        const auto& entry = c->e->jacobian_pattern()[j];
        const int k = where[static_cast<size_t>(entry.row)];
        if (k < 0) continue;
        const double s = c->sign ? (*c->sign)[static_cast<size_t>(k)] : 1.0;
        grad[static_cast<size_t>(k) * static_cast<size_t>(c->n) + static_cast<size_t>(entry.col)] = s * jac[j];
      }
    }
  };
  VectorContext eq_ctx{&e, &eq_rows, nullptr, nullptr, n, m}, in_ctx{&e, &in_rows, &in_sign, &in_bound, n, m};
  if (!eq_rows.empty()) opt.add_equality_mconstraint(vector_constraint, &eq_ctx, std::vector<double>(eq_rows.size(), 1e-9));
  if (!in_rows.empty()) opt.add_inequality_mconstraint(vector_constraint, &in_ctx, std::vector<double>(in_rows.size(), 1e-9));
  opt.set_xtol_rel(o.tolerance);
  opt.set_maxeval(o.max_iterations * 10);
  x = StartingPoint(f, lo, hi);
  double value = 0.0;
  nlopt::result r = nlopt::FAILURE;
  try {
    r = opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::exception& ex) {
    message = std::string("SLSQP: ") + ex.what();
  }
  iterations = ctx.evaluations;
  // SLSQP reports no infeasibility of its own: check the constraints at its answer.
  std::vector<double> g(static_cast<size_t>(m));
  e.Constraints(x.data(), g.data());
  double violation = 0.0;
  for (int k = 0; k < m; ++k) {
    const double scale = std::max({1.0, std::abs(g_lo[k]) < kInf ? std::abs(g_lo[k]) : 0.0,
                                   std::abs(g_hi[k]) < kInf ? std::abs(g_hi[k]) : 0.0});
    violation = std::max(violation, std::max(g_lo[k] - g[k], g[k] - g_hi[k]) / scale);
  }
  if (violation > 1e-6) {
    message = "SLSQP: ended with a constraint violated by " + std::to_string(violation) + " (relative): infeasible";
    return DrillingStatus::kInfeasible;
  }
  if (r > 0 || r == nlopt::ROUNDOFF_LIMITED) {
    if (message.empty()) message = "SLSQP: converged (nlopt result " + std::to_string(static_cast<int>(r)) + ")";
    return DrillingStatus::kOptimal;
  }
  if (message.empty()) message = "SLSQP: failed (nlopt result " + std::to_string(static_cast<int>(r)) + ")";
  return DrillingStatus::kFailed;
}

void Validate(const DrillingProblem& p) {
  const std::string where = "drilling optimisation";
  if (p.intervals.empty()) throw InputError(where + ": no interval");
  const DrillingLimits& l = p.limits;
  if (!(l.max_wob > 0.0) || !(l.max_rotary_speed > 0.0) || l.min_wob < 0.0 || l.min_rotary_speed < 0.0) {
    throw InputError(where + ": the WOB and rotary-speed limits must be positive (max) and non-negative (min)");
  }
  if (l.stick_slip_wob.size() != l.stick_slip_min_speed.size() || l.stick_slip_wob.size() == 1) {
    throw InputError(where + ": the stick-slip table needs as many speeds as WOBs, at least 2 points");
  }
  for (size_t k = 1; k < l.stick_slip_wob.size(); ++k) {
    if (!(l.stick_slip_wob[k] > l.stick_slip_wob[k - 1])) throw InputError(where + ": the stick-slip WOBs must increase");
  }
  for (size_t i = 0; i < p.intervals.size(); ++i) {
    const DrillingInterval& iv = p.intervals[i];
    if (!(iv.footage > 0.0) || !(iv.conditions.bit_diameter > 0.0) || iv.rock_stiffness < 0.0) {
      throw InputError(where + ": interval " + std::to_string(i + 1) +
                       " needs a positive footage and bit diameter and a non-negative rock stiffness");
    }
  }
  if (!(p.wear.final_wear > p.initial_wear) || p.initial_wear < 0.0 || !(p.wear.max_wob_per_diameter > 4.0) ||
      !(p.wear.abrasiveness_h > 0.0)) {
    throw InputError(where + ": tooth wear needs 0 <= initial < final wear, (W/d)max > 4 klb/in and tauH > 0");
  }
}

}  // namespace

std::string ToString(DrillingStatus s) {
  switch (s) {
    case DrillingStatus::kOptimal: return "optimal";
    case DrillingStatus::kInfeasible: return "infeasible";
    case DrillingStatus::kIterationLimit: return "iteration limit";
    case DrillingStatus::kFailed: return "failed";
  }
  return "failed";
}

DrillingSolution OptimizeDrilling(const DrillingProblem& p, const DrillingOptions& o) {
  Validate(p);
  const auto start = std::chrono::steady_clock::now();
  const Formulation f(p);
  const Evaluator e(f);
  DrillingSolution out;
  std::vector<double> lo, hi;
  f.Bounds(lo, hi);
  for (int k = 0; k < f.num_variables(); ++k) {
    if (lo[k] > hi[k]) {
      out.status = DrillingStatus::kInfeasible;
      out.message = "the bounds cross (e.g. the minimum WOB or RPM above the maximum, or the WOB limit below the "
                    "threshold weight): no feasible point";
      return out;
    }
  }
  std::vector<double> x;
  out.status = o.method == DrillingMethod::kIpopt ? RunIpopt(f, e, o, x, out.iterations, out.message)
                                                  : RunSlsqp(f, e, o, x, out.iterations, out.message);
  out.solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (x.size() != static_cast<size_t>(f.num_variables())) return out;
  out.objective = e.Objective(x.data());
  std::vector<double> g_lo, g_hi;
  f.ConstraintBounds(g_lo, g_hi);
  double time = 0.0, footage = 0.0;
  for (int i = 0; i < f.intervals(); ++i) {
    double v[4], obj, g[kConstraintCount];
    f.Gather(i, x.data(), v, false);
    f.Local(i, v, &obj, g);
    const DrillingInterval& iv = p.intervals[static_cast<size_t>(i)];
    model::BitConditions<double> c = iv.conditions;
    c.wob = v[0], c.rotary_speed = v[1], c.tooth_wear = v[2];
    IntervalSolution s;
    s.wob = v[0];
    s.rotary_speed = v[1];
    s.rop = model::BourgoyneYoungRop(iv.coefficients, p.normals, c);
    s.torque = g[kTorque];
    s.drawworks_power = g[kPower];
    s.wear_start = v[2];
    const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::abs(b)); };
    if (near(v[0], lo[f.Global(i, 0)])) s.active.push_back("min_wob");
    if (near(v[0], hi[f.Global(i, 0)])) s.active.push_back("max_wob");
    if (near(v[1], lo[f.Global(i, 1)])) s.active.push_back("min_rotary_speed");
    if (near(v[1], hi[f.Global(i, 1)])) s.active.push_back("max_rotary_speed");
    if (f.enabled(kTorque) && near(g[kTorque], p.limits.max_torque)) s.active.push_back(ConstraintName(kTorque));
    if (f.enabled(kPower) && near(g[kPower], p.limits.max_drawworks_power)) s.active.push_back(ConstraintName(kPower));
    if (f.enabled(kStick) && std::abs(g[kStick]) <= 1e-6 * std::max(1.0, v[1])) s.active.push_back(ConstraintName(kStick));
    if (f.bit_run()) {
      const model::BitRun<double> run = model::BitRunAt(iv.coefficients, p.normals, p.wear, c);
      s.wear_end = p.wear.final_wear;
      s.time = run.life;
      footage = run.footage;
      time = run.life;
      out.cost_per_metre = out.objective;
    } else {
      s.wear_end = v[3];
      s.time = iv.footage / s.rop;
      if (near(v[3], p.wear.final_wear)) s.active.push_back("final_wear");
      time += s.time;
      footage += iv.footage;
    }
    out.intervals.push_back(s);
  }
  out.footage = footage;
  out.bit_life = time;
  out.mean_rop = time > 0.0 ? footage / time : 0.0;
  if (!f.bit_run()) {
    out.cost_per_metre = (p.costs.bit_cost + p.costs.rig_rate * (p.costs.trip_time_h + time / units::kHour)) / footage;
  }
  return out;
}

}  // namespace derrick::solvers
