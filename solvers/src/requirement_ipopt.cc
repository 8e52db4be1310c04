#include "requirement_backends.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpTNLP.hpp>

#include "derrick/solvers/jet_cost_function.h"
#include "ipopt_application.h"

namespace derrick::solvers {
namespace {

// The Ipopt envelope: Σ max(0, violation)² ≤ ε in units of target². That bounds each violation by
// √ε; the edges are drawn 2√ε inside the requirement so that a point at Ipopt's own feasibility
// tolerance on c still meets it.
constexpr double kEnvelopeTolerance = 1e-8;
constexpr double kEnvelopeMargin = 2e-4;

// The envelope formulation of RequirementMethod::kIpoptEnvelope as an Ipopt TNLP, with exact
// gradients from the TuningJet evaluation of the response.
class EnvelopeNlp final : public Ipopt::TNLP {
 public:
  EnvelopeNlp(RequirementEvaluator& evaluator, int threads)
      : evaluator_(evaluator), jet_(*evaluator.problem().response, Scales(evaluator.problem()), 1.0, threads) {
    const RequirementProblem& pr = evaluator.problem();
    const StepRequirements& r = pr.requirements;
    const std::vector<double>& t = evaluator.times();
    const size_t m = t.size();
    const double h = pr.sample_time;
    // "From T on" starts at the last sample at or before step_time + T (see the header); the
    // 1e-9 keeps a sample that lands on step_time + T up to rounding.
    auto from = [&](double duration) {
      return std::isfinite(duration) ? (std::floor((pr.step_time + duration) / h + 1e-9) - 1e-9) * h : INFINITY;
    };
    const double rise_from = from(r.rise_time), settle_from = from(r.settling_time);
    const double tail_start = t.back() - 0.05 * (t.back() - t.front());
    upper_.assign(m, INFINITY);
    lower_.assign(m, -INFINITY);
    for (size_t k = 0; k < m; ++k) {
      if (t[k] < pr.step_time) continue;
      double u = 1.0 + r.overshoot, l = -INFINITY;
      if (t[k] >= rise_from) l = 0.9;
      if (t[k] >= settle_from) {
        u = std::min(u, 1.0 + r.band);
        l = std::max(l, 1.0 - r.band);
      }
      if (t[k] >= tail_start && std::isfinite(r.steady_state_error)) {
        u = std::min(u, 1.0 + r.steady_state_error);
        l = std::max(l, 1.0 - r.steady_state_error);
      }
      upper_[k] = u - kEnvelopeMargin;
      lower_[k] = l + kEnvelopeMargin;
    }
    if (std::any_of(upper_.begin(), upper_.end(), [](double u) { return std::isfinite(u); })) {
      edges_.push_back({&upper_, 1.0});
    }
    if (std::any_of(lower_.begin(), lower_.end(), [](double l) { return std::isfinite(l); })) {
      edges_.push_back({&lower_, -1.0});
    }
  }

  // Ipopt's final iterate (empty if it never reached finalize_solution), its iterations and its
  // overall NLP error there (< 0: unknown).
  const std::vector<double>& solution() const { return solution_; }
  int iterations() const { return iterations_; }
  double kkt_error() const { return kkt_error_; }
  int num_edges() const { return static_cast<int>(edges_.size()); }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = evaluator_.num_parameters();
    m = num_edges();
    nnz_jac_g = n * m;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    for (int j = 0; j < n; ++j) {
      // Ipopt reads |bound| ≥ 1e19 as none, which BoundedParameter's ±1e300 becomes.
      x_l[j] = std::max(evaluator_.lower()[j], -1e20);
      x_u[j] = std::min(evaluator_.upper()[j], 1e20);
    }
    for (int i = 0; i < m; ++i) {
      g_l[i] = -1e20;
      g_u[i] = 1.0;  // c/ε ≤ 1
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) std::copy(evaluator_.z0().begin(), evaluator_.z0().begin() + n, x);
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    if (!Simulate(x, false)) return false;
    f = Objective(nullptr);
    return true;
  }

  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    if (!Simulate(x, true)) return false;
    Objective(grad);
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Number* g) override {
    if (!Simulate(x, false)) return false;
    for (int i = 0; i < m; ++i) g[i] = Edge(edges_[i], nullptr);
    return true;
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (int i = 0; i < m; ++i) {
        for (int j = 0; j < n; ++j) {
          rows[i * n + j] = i;
          cols[i * n + j] = j;
        }
      }
      return true;
    }
    if (!Simulate(x, true)) return false;
    for (int i = 0; i < m; ++i) Edge(edges_[i], values + i * n);
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index iteration, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iteration;
    // Ipopt 3.11 limits CPU time only; the options promise wall time and a simulation budget.
    return evaluator_.remaining_evaluations() > 0 && evaluator_.remaining_seconds() > 0.0;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    solution_.assign(x, x + n);
    kkt_error_ = FinalNlpError(status, ip_cq);
  }

 private:
  struct EdgeSide {
    const std::vector<double>* edge;  // per sample, in v = y/target; ±inf where none
    double sign;                      // +1: v ≤ edge; −1: v ≥ edge
  };

  static std::vector<double> Scales(const RequirementProblem& problem) {
    std::vector<double> s;
    for (const BoundedParameter& p : problem.parameters) s.push_back(p.scale);
    return s;
  }

  // Makes y_ (and, with `derivatives`, dy_ = ∂y/∂z, m × n row-major) those of x. Ipopt asks for
  // values and derivatives at the same point in separate calls; each simulation is done once.
  bool Simulate(const Ipopt::Number* x, bool derivatives) {
    const int n = evaluator_.num_parameters();
    const bool same = have_values_ && std::equal(x_.begin(), x_.end(), x);
    if (same && (!derivatives || have_derivatives_ || !ok_)) return ok_;
    const RequirementProblem& pr = evaluator_.problem();
    const int m = pr.response->num_residuals();
    x_.assign(x, x + n);
    y_.assign(m, 0.0);
    have_derivatives_ = false;
    if (derivatives) {
      dy_.assign(static_cast<size_t>(m) * n, 0.0);
      double* jacobians[] = {dy_.data()};
      const double* parameters[] = {x};
      evaluator_.CountEvaluations((n + TuningJet::DIMENSION - 1) / TuningJet::DIMENSION);
      ok_ = jet_.Evaluate(parameters, y_.data(), jacobians) &&
            std::all_of(dy_.begin(), dy_.end(), [](double d) { return std::isfinite(d); }) &&
            std::all_of(y_.begin(), y_.end(), [](double v) { return std::isfinite(v); });
      have_derivatives_ = ok_;
    } else {
      ok_ = evaluator_.Simulate(x, y_);
    }
    // The Jet passes carry the values too; a point is recorded once, whichever pass came first.
    if (!same) evaluator_.Record(x, ok_ ? &y_ : nullptr);
    have_values_ = true;
    return ok_;
  }

  // J/J₀ = Σ h·(r_k − y_k)²/J₀ and its gradient −2h/J₀·Σ (r_k − y_k)·∂y_k/∂z.
  double Objective(double* gradient) const {
    const int n = evaluator_.num_parameters();
    const double h = evaluator_.problem().sample_time, j0 = evaluator_.initial_ise();
    double sum = 0.0;
    if (gradient) std::fill(gradient, gradient + n, 0.0);
    for (size_t k = 0; k < y_.size(); ++k) {
      const double e = evaluator_.reference(k) - y_[k];
      sum += h * e * e;
      if (gradient) {
        for (int j = 0; j < n; ++j) gradient[j] -= 2.0 * h * e * dy_[k * n + j] / j0;
      }
    }
    return sum / j0;
  }

  // c/ε = Σ_k max(0, s·(v_k − edge_k))²/ε and its gradient.
  double Edge(const EdgeSide& side, double* gradient) const {
    const int n = evaluator_.num_parameters();
    const double target = evaluator_.problem().target;
    double sum = 0.0;
    if (gradient) std::fill(gradient, gradient + n, 0.0);
    for (size_t k = 0; k < y_.size(); ++k) {
      const double edge = (*side.edge)[k];
      if (!std::isfinite(edge)) continue;
      const double violation = side.sign * (y_[k] / target - edge);
      if (violation <= 0.0) continue;
      sum += violation * violation;
      if (gradient) {
        const double w = 2.0 * violation * side.sign / target / kEnvelopeTolerance;
        for (int j = 0; j < n; ++j) gradient[j] += w * dy_[k * n + j];
      }
    }
    return sum / kEnvelopeTolerance;
  }

  RequirementEvaluator& evaluator_;
  JetCostFunction jet_;
  std::vector<double> upper_, lower_;
  std::vector<EdgeSide> edges_;
  std::vector<double> x_, y_, dy_;
  bool have_values_ = false, have_derivatives_ = false, ok_ = false;
  std::vector<double> solution_;
  int iterations_ = 0;
  double kkt_error_ = -1.0;
};

}  // namespace

SolverOutcome RunRequirementIpopt(RequirementEvaluator& evaluator, const RequirementOptions& options) {
  // Ipopt's tol: the KKT error at which it stops; kConverged stands for it.
  constexpr double kTolerance = 1e-6;
  const auto ipopt_lock = LockIpopt();  // before the application, released after it
  SolverOutcome out;
  Ipopt::SmartPtr<EnvelopeNlp> nlp = new EnvelopeNlp(evaluator, options.threads);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  try {
    app = MakeIpoptApplication();
  } catch (const std::exception& e) {
    out.termination = e.what();
    return out;
  }
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  // The simulation budget bounds the iterations too (each takes at least one simulation).
  app->Options()->SetIntegerValue("max_iter", std::max(1, options.max_evaluations));
  // Ipopt would otherwise relax the bounds by 1e-8 and simulate just outside them.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetNumericValue("tol", kTolerance);
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  try {
    status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  } catch (const std::exception& e) {
    out.termination = std::string("Ipopt: ") + e.what();
    return out;
  }
  const bool budget_left = evaluator.remaining_evaluations() > 0;  // before the final iterate's evaluation
  if (!nlp->solution().empty()) evaluator.At(nlp->solution().data());
  out.iterations = nlp->iterations();
  out.optimality = nlp->kkt_error();
  out.optimality_tolerance = kTolerance;
  out.termination = "Ipopt: " + DescribeIpoptStatus(status) + DescribeKktError(nlp->kkt_error(), kTolerance);
  switch (status) {
    case Ipopt::Solve_Succeeded: out.status = SolverStatus::kConverged; break;
    case Ipopt::Maximum_Iterations_Exceeded: out.status = SolverStatus::kIterationLimit; break;
    case Ipopt::Maximum_CpuTime_Exceeded: out.status = SolverStatus::kTimeLimit; break;
    case Ipopt::User_Requested_Stop:  // intermediate_callback: the budget or the wall time ran out
      out.status = budget_left ? SolverStatus::kTimeLimit : SolverStatus::kIterationLimit;
      break;
    case Ipopt::Invalid_Problem_Definition:
    case Ipopt::Invalid_Option:
    case Ipopt::Unrecoverable_Exception:
    case Ipopt::NonIpopt_Exception_Thrown:
    case Ipopt::Insufficient_Memory:
    case Ipopt::Internal_Error: out.status = SolverStatus::kFailed; break;
    default: out.status = SolverStatus::kStalled; break;
  }
  return out;
}

}  // namespace derrick::solvers
