#pragma once

// The formulation of WOB/RPM optimisation (drilling_optimizer.h), shared by its backends (Ipopt and
// NLopt's SLSQP, drilling_backends.h): the variables of each interval, its objective contribution and
// constraints as templates on the scalar, and their first and second derivatives by automatic
// differentiation (ceres::Jet, SecondOrderJet), assembled into the banded sparse Jacobian and
// Hessian that Ipopt takes. Every function of an interval reads only that interval's four local
// slots (W, N, previous wear, wear), which is what makes the Jacobian and the Hessian banded.

#include <algorithm>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include <ceres/jet.h>

#include "derrick/solvers/drilling_optimizer.h"
#include "derrick/solvers/second_order_jet.h"
#include "derrick/units/units.h"

namespace derrick::solvers::drilling {

using Jet = ceres::Jet<double, 4>;
using Jet2 = SecondOrderJet<4>;  // exact Hessians of the local functions
constexpr double kInf = 1e20;     // Ipopt's "no bound" (≥ 1e19)

// The constraints every interval may have, in this order; only the enabled ones enter the NLP.
enum Constraint { kWear = 0, kTorque, kPower, kStick, kConstraintCount };
/// The limit's name as DrillingSolution reports it ("max_torque", …).
const char* ConstraintName(int c);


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
    g[kTorque] = TopDriveTorque(iv, p_.limits, rop, v[1]);
    g[kPower] = DrawworksPower(p_.limits, v[0], rop);
    g[kStick] = enabled_[kStick] ? v[1] - StickSlipMinSpeed(p_.limits, v[0]) : T(0.0);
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

/// A feasible-looking start: mid-range W and N, the wear chained forward from them.
std::vector<double> StartingPoint(const Formulation& f, const std::vector<double>& lo, const std::vector<double>& hi);

}  // namespace derrick::solvers::drilling
