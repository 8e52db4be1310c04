#include "drilling_backends.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "nlopt_result.h"


namespace derrick::solvers::drilling {

// NLopt's SLSQP on the same functions, for the cross-check.
SolverOutcome RunSlsqp(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x) {
  SolverOutcome out;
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
  std::string failure;
  try {
    r = opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::exception& ex) {
    failure = ex.what();
  }
  out.iterations = ctx.evaluations;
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
    out.status = SolverStatus::kInfeasible;
    out.termination = "SLSQP: ended with a constraint violated by " + std::to_string(violation) + " (relative)";
    return out;
  }
  out.status = failure.empty() ? NloptStatus(r) : SolverStatus::kFailed;
  out.termination = "SLSQP: " + (failure.empty() ? DescribeNloptResult(r) : failure) + " (nlopt result " +
                    std::to_string(static_cast<int>(r)) + ")";
  return out;
}

}  // namespace derrick::solvers::drilling
