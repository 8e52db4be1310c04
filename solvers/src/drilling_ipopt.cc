#include "drilling_backends.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpTNLP.hpp>

#include "ipopt_application.h"

namespace derrick::solvers::drilling {
namespace {

// The formulation as an Ipopt TNLP: bounds, sparsity patterns and values from the Evaluator.
class DrillingNlp final : public Ipopt::TNLP {
 public:
  DrillingNlp(const Formulation& f, const Evaluator& e) : f_(f), e_(e) {
    f.Bounds(lo_, hi_);
    f.ConstraintBounds(g_lo_, g_hi_);
  }
  std::vector<double> x;  ///< the final iterate
  int iterations = 0;
  double kkt_error = -1.0;  ///< Ipopt's overall (scaled) NLP error at x, what `tol` bounds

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
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* xs, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    x.assign(xs, xs + n);
    kkt_error = FinalNlpError(status, ip_cq);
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

}  // namespace

SolverOutcome RunIpopt(const Formulation& f, const Evaluator& e, const DrillingOptions& o, std::vector<double>& x) {
  const auto ipopt_lock = LockIpopt();  // first: released after the application below
  SolverOutcome out;
  Ipopt::SmartPtr<DrillingNlp> nlp = new DrillingNlp(f, e);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  try {
    app = MakeIpoptApplication();
  } catch (const std::exception& error) {
    out.termination = error.what();
    return out;
  }
  app->Options()->SetNumericValue("tol", o.tolerance);
  app->Options()->SetIntegerValue("max_iter", o.max_iterations);
  app->Options()->SetStringValue("hessian_approximation", "exact");
  const Ipopt::ApplicationReturnStatus s = app->OptimizeTNLP(nlp);
  x = nlp->x;
  out.iterations = nlp->iterations;
  out.optimality = nlp->kkt_error;
  out.optimality_tolerance = o.tolerance;
  const std::string kkt = DescribeKktError(nlp->kkt_error, o.tolerance);
  switch (s) {
    case Ipopt::Solve_Succeeded: out.status = SolverStatus::kConverged; out.termination = "Ipopt: solved" + kkt; break;
    case Ipopt::Solved_To_Acceptable_Level:
      out.status = SolverStatus::kStalled;
      out.termination = "Ipopt: solved to an acceptable level only" + kkt;
      break;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      out.status = SolverStatus::kStalled;
      out.termination = "Ipopt: search direction became too small" + kkt;
      break;
    case Ipopt::Infeasible_Problem_Detected:
      out.status = SolverStatus::kInfeasible;
      out.termination = "Ipopt: the limits admit no feasible point (locally infeasible)";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      out.status = SolverStatus::kIterationLimit;
      out.termination = "Ipopt: iteration limit" + kkt;
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      out.status = SolverStatus::kTimeLimit;
      out.termination = "Ipopt: CPU time limit" + kkt;
      break;
    default:
      out.status = SolverStatus::kFailed;
      out.termination = "Ipopt: " + DescribeIpoptStatus(s) + " (return status " + std::to_string(static_cast<int>(s)) + ")";
      break;
  }
  return out;
}

}  // namespace derrick::solvers::drilling
