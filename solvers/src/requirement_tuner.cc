#include "derrick/solvers/requirement_tuner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include <IpIpoptApplication.hpp>

#include "ipopt_application.h"
#include <IpTNLP.hpp>
#include <nlopt.hpp>

#include "derrick/input_error.h"
#include "derrick/solvers/jet_cost_function.h"

namespace derrick::solvers {
namespace {

using Clock = std::chrono::steady_clock;

// A failed simulation must look worse than any the optimisers would accept, yet stay finite so
// that COBYLA's linear and BOBYQA's quadratic models survive the point.
constexpr double kFailedObjective = 1e4;
constexpr double kFailedViolation = 100.0;
constexpr double kPenaltyWeight = 100.0;  // μ of the penalised objective (kBobyqa, kCrs2Local)
constexpr double kNoBound = 1e300;        // TuningParameter's "no bound"
// The Ipopt envelope: Σ max(0, violation)² ≤ ε in units of target². That bounds each violation by
// √ε; the edges are drawn 2√ε inside the requirement so that a point at Ipopt's own feasibility
// tolerance on c still meets it.
constexpr double kEnvelopeTolerance = 1e-8;
constexpr double kEnvelopeMargin = 2e-4;

enum class Characteristic { kRiseTime, kSettlingTime, kOvershoot, kSteadyStateError };

struct Requirement {
  Characteristic characteristic;
  double bound;
};

// One evaluated parameter point, in the optimiser's variable z.
struct Point {
  std::vector<double> z;
  bool ok = false;
  double ise = NAN;
  double objective = kFailedObjective;  // J/J₀
  std::vector<double> g;                // one per finite requirement
  double worst = kFailedViolation;      // max(0, max g)
  StepInfo info;

  bool feasible() const { return ok && worst <= 0.0; }
  double penalised() const {
    double sum = 0.0;
    for (double gi : g) sum += gi > 0.0 ? gi * gi : 0.0;
    return objective + kPenaltyWeight * sum;
  }
};

// Feasible beats infeasible; among feasible the smaller ISE; among infeasible the smaller worst
// violation. This is the order the thesis's requirements impose: meeting them comes first.
bool Better(const Point& a, const Point& b) {
  if (a.ok != b.ok) return a.ok;
  if (a.feasible() != b.feasible()) return a.feasible();
  if (a.feasible()) return a.objective < b.objective;
  if (a.worst != b.worst) return a.worst < b.worst;
  return a.objective < b.objective;
}

// Simulates the response, reads it as the optimisers need it, and keeps the best point. Holds all
// the run's mutable state; one per SolveRequirements call, used from one thread.
class Evaluator {
 public:
  Evaluator(const RequirementProblem& problem, const RequirementOptions& options)
      : problem_(problem), options_(options), start_(Clock::now()) {
    const int m = problem.response->num_residuals();
    for (int k = 0; k < m; ++k) t_.push_back(k * problem.sample_time);
    const StepRequirements& r = problem.requirements;
    if (std::isfinite(r.rise_time)) requirements_.push_back({Characteristic::kRiseTime, r.rise_time});
    if (std::isfinite(r.settling_time)) requirements_.push_back({Characteristic::kSettlingTime, r.settling_time});
    if (std::isfinite(r.overshoot)) requirements_.push_back({Characteristic::kOvershoot, r.overshoot});
    if (std::isfinite(r.steady_state_error)) {
      requirements_.push_back({Characteristic::kSteadyStateError, r.steady_state_error});
    }
    for (const TuningParameter& p : problem.parameters) {
      lower_.push_back(p.lower / p.scale);
      upper_.push_back(p.upper / p.scale);
      z0_.push_back(p.initial / p.scale);
    }
  }

  int num_parameters() const { return static_cast<int>(z0_.size()); }
  int num_requirements() const { return static_cast<int>(requirements_.size()); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  const std::vector<double>& z0() const { return z0_; }
  const std::vector<double>& times() const { return t_; }
  const RequirementProblem& problem() const { return problem_; }

  std::vector<double> ToParameters(const double* z) const {
    std::vector<double> p(z0_.size());
    for (size_t j = 0; j < p.size(); ++j) {
      const TuningParameter& tp = problem_.parameters[j];
      // Clamp the round-off of scale·(bound/scale) back onto the bound.
      p[j] = std::clamp(tp.scale * z[j], tp.lower, tp.upper);
    }
    return p;
  }

  // Simulates at z in double, unless z is the point simulated last (NLopt asks for the objective
  // and then the constraints at the same point).
  const Point& At(const double* z) {
    if (last_ && std::equal(last_->z.begin(), last_->z.end(), z)) return *last_;
    std::vector<double> y;
    const bool ok = Simulate(z, y);
    return Record(z, ok ? &y : nullptr);
  }

  // One counted double simulation at z, without recording it.
  bool Simulate(const double* z, std::vector<double>& y) {
    y.assign(problem_.response->num_residuals(), 0.0);
    const std::vector<double> p = ToParameters(z);
    ++evaluations_;
    if (!problem_.response->Evaluate(p.data(), y.data())) return false;
    // A model outside ResidualModelOf may break the no-NaN contract; treat it as a failure too.
    return std::all_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); });
  }

  // J = Σ h·(r_k − y_k)², the ISE by the rectangle rule (as metrics::PerformanceAccumulator).
  double Ise(const std::vector<double>& y) const {
    double ise = 0.0;
    for (size_t k = 0; k < t_.size(); ++k) {
      const double e = reference(k) - y[k];
      ise += problem_.sample_time * e * e;
    }
    return ise;
  }

  // Reads a response simulated at z (by At, or by the Jet passes of the Ipopt method); nullptr
  // when the simulation failed.
  const Point& Record(const double* z, const std::vector<double>* y) {
    Point point = Assess(y);
    point.z.assign(z, z + z0_.size());
    if (!best_ || Better(point, *best_)) best_ = point;
    last_ = std::move(point);
    if (options_.on_evaluation) options_.on_evaluation(evaluations_, last_->objective, last_->worst);
    return *last_;
  }

  // J₀, the normaliser of the objective: set once from the start.
  void SetInitialIse(double ise) { ise0_ = ise > 0.0 ? ise : 1.0; }
  double initial_ise() const { return ise0_; }
  // The reference of the ISE: 0 before the step, the target from it on.
  double reference(size_t k) const { return t_[k] >= problem_.step_time ? problem_.target : 0.0; }
  void CountEvaluations(int n) { evaluations_ += n; }
  int evaluations() const { return evaluations_; }
  int remaining_evaluations() const { return options_.max_evaluations - evaluations_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double remaining_seconds() const { return options_.max_seconds - elapsed(); }
  const std::optional<Point>& best() const { return best_; }

 private:
  Point Assess(const std::vector<double>* y) const {
    Point point;
    point.g.assign(requirements_.size(), kFailedViolation);
    if (!y || !std::all_of(y->begin(), y->end(), [](double v) { return std::isfinite(v); })) return point;
    const double target = problem_.target;
    point.ok = true;
    point.ise = Ise(*y);
    point.objective = point.ise / ise0_;
    point.info = ComputeStepInfo(t_, *y, target, problem_.step_time, problem_.requirements.band);
    const double band = problem_.requirements.band;
    const double duration = t_.back() - problem_.step_time;
    point.worst = 0.0;
    for (size_t i = 0; i < requirements_.size(); ++i) {
      double value = 0.0;
      switch (requirements_[i].characteristic) {
        case Characteristic::kRiseTime:
          value = point.info.rise_time;
          if (!std::isfinite(value)) value = duration * (1.0 + (0.9 - point.info.peak / target) / 0.9);
          break;
        case Characteristic::kSettlingTime:
          value = point.info.settling_time;
          if (!std::isfinite(value)) {
            const double excess = std::abs(y->back() - target) / std::abs(target) - band;
            value = duration * (1.0 + std::max(0.0, excess) / band);
          }
          break;
        case Characteristic::kOvershoot: value = point.info.overshoot; break;
        case Characteristic::kSteadyStateError: value = point.info.steady_state_error; break;
      }
      point.g[i] = (value - requirements_[i].bound) / requirements_[i].bound;
      point.worst = std::max(point.worst, point.g[i]);
    }
    return point;
  }

  const RequirementProblem& problem_;
  const RequirementOptions& options_;
  Clock::time_point start_;
  std::vector<double> t_;
  std::vector<Requirement> requirements_;
  std::vector<double> lower_, upper_, z0_;
  double ise0_ = 1.0;
  int evaluations_ = 0;
  std::optional<Point> last_, best_;
};

// ---------------------------------------------------------------------------------------------
// NLopt

double Objective(unsigned, const double* z, double*, void* data) {
  return static_cast<Evaluator*>(data)->At(z).objective;
}

double PenalisedObjective(unsigned, const double* z, double*, void* data) {
  return static_cast<Evaluator*>(data)->At(z).penalised();
}

void Constraints(unsigned m, double* result, unsigned, const double* z, double*, void* data) {
  const Point& point = static_cast<Evaluator*>(data)->At(z);
  for (unsigned i = 0; i < m; ++i) result[i] = point.g[i];
}

std::string Describe(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "objective limit reached";
    case nlopt::FTOL_REACHED: return "objective tolerance reached";
    case nlopt::XTOL_REACHED: return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED: return "evaluation limit reached";
    case nlopt::MAXTIME_REACHED: return "time limit reached";
    case nlopt::ROUNDOFF_LIMITED: return "stopped by round-off";
    case nlopt::FORCED_STOP: return "forced stop";
    default: return "failure";
  }
}

// The outcome of one optimiser run: its termination in words, and whether it failed as software
// (bad arguments, out of memory), as opposed to stopping without meeting the requirements.
struct RunOutcome {
  std::string message;
  bool failed = false;
};

// One NLopt run from z (updated in place). Limits come from the evaluator's remaining budget, so
// that the runs of kCrs2Local share one.
RunOutcome RunNlopt(nlopt::algorithm algorithm, bool constrained, bool penalised, int max_evaluations,
                    Evaluator& evaluator, std::vector<double>& z) {
  const int n = evaluator.num_parameters();
  nlopt::opt opt(algorithm, n);
  opt.set_lower_bounds(evaluator.lower());
  opt.set_upper_bounds(evaluator.upper());
  if (penalised) {
    opt.set_min_objective(PenalisedObjective, &evaluator);
  } else {
    opt.set_min_objective(Objective, &evaluator);
  }
  if (constrained) {
    opt.add_inequality_mconstraint(Constraints, &evaluator, std::vector<double>(evaluator.num_requirements(), 0.0));
  }
  // A first step of one scale (what a scale means, TuningParameter), at most a quarter of the box.
  std::vector<double> step(n);
  for (int j = 0; j < n; ++j) {
    const double range = evaluator.upper()[j] - evaluator.lower()[j];
    step[j] = range > 0.0 ? std::min(1.0, 0.25 * range) : 1.0;
  }
  opt.set_initial_step(step);
  opt.set_maxeval(std::max(1, max_evaluations));
  opt.set_maxtime(std::max(1e-3, evaluator.remaining_seconds()));
  // A ten-thousandth of a scale is below anything a step response resolves.
  opt.set_xtol_abs(std::vector<double>(n, 1e-4));
  const std::string name = opt.get_algorithm_name();
  double f = 0.0;
  try {
    return {name + ": " + Describe(opt.optimize(z, f)), false};
  } catch (const nlopt::roundoff_limited&) {
    return {name + ": " + Describe(nlopt::ROUNDOFF_LIMITED), false};
  } catch (const nlopt::forced_stop&) {
    return {name + ": " + Describe(nlopt::FORCED_STOP), false};
  } catch (const std::exception& e) {
    return {name + ": " + e.what(), true};
  }
}

// ---------------------------------------------------------------------------------------------
// Ipopt on the envelope

class EnvelopeNlp final : public Ipopt::TNLP {
 public:
  EnvelopeNlp(Evaluator& evaluator, int threads)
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

  // Ipopt's final iterate (empty if it never reached finalize_solution).
  const std::vector<double>& solution() const { return solution_; }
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
      // Ipopt reads |bound| ≥ 1e19 as none, which TuningParameter's ±1e300 becomes.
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

  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    // Ipopt 3.11 limits CPU time only; the options promise wall time and a simulation budget.
    return evaluator_.remaining_evaluations() > 0 && evaluator_.remaining_seconds() > 0.0;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_.assign(x, x + n);
  }

 private:
  struct EdgeSide {
    const std::vector<double>* edge;  // per sample, in v = y/target; ±inf where none
    double sign;                      // +1: v ≤ edge; −1: v ≥ edge
  };

  static std::vector<double> Scales(const RequirementProblem& problem) {
    std::vector<double> s;
    for (const TuningParameter& p : problem.parameters) s.push_back(p.scale);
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

  Evaluator& evaluator_;
  JetCostFunction jet_;
  std::vector<double> upper_, lower_;
  std::vector<EdgeSide> edges_;
  std::vector<double> x_, y_, dy_;
  bool have_values_ = false, have_derivatives_ = false, ok_ = false;
  std::vector<double> solution_;
};

RunOutcome RunIpopt(Evaluator& evaluator, const RequirementOptions& options) {
  Ipopt::SmartPtr<EnvelopeNlp> nlp = new EnvelopeNlp(evaluator, options.threads);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  try {
    app = MakeIpoptApplication();
  } catch (const std::exception& e) {
    return {e.what(), true};
  }
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  // The simulation budget bounds the iterations too (each takes at least one simulation).
  app->Options()->SetIntegerValue("max_iter", std::max(1, options.max_evaluations));
  // Ipopt would otherwise relax the bounds by 1e-8 and simulate just outside them.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetNumericValue("tol", 1e-6);
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  try {
    status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  } catch (const std::exception& e) {
    return {std::string("Ipopt: ") + e.what(), true};
  }
  if (!nlp->solution().empty()) evaluator.At(nlp->solution().data());
  const bool failed = status == Ipopt::Invalid_Problem_Definition || status == Ipopt::Invalid_Option ||
                      status == Ipopt::Unrecoverable_Exception || status == Ipopt::NonIpopt_Exception_Thrown ||
                      status == Ipopt::Insufficient_Memory || status == Ipopt::Internal_Error;
  return {"Ipopt: " + DescribeIpoptStatus(status), failed};
}

// ---------------------------------------------------------------------------------------------

void Validate(const RequirementProblem& problem, const RequirementOptions& options) {
  const std::string where = "requirement tuning";
  ValidateTuningParameters(problem.parameters, where);
  if (!problem.response) throw InputError(where + ": no response model");
  if (problem.response->num_parameters() != static_cast<int>(problem.parameters.size())) {
    std::ostringstream os;
    os << where << ": the response model takes " << problem.response->num_parameters() << " parameters, "
       << problem.parameters.size() << " are tuned";
    throw InputError(os.str());
  }
  const int m = problem.response->num_residuals();
  if (m < 3) throw InputError(where + ": the response needs at least 3 samples");
  if (!(problem.sample_time > 0.0) || !std::isfinite(problem.sample_time)) {
    throw InputError(where + ": the sample time must be > 0");
  }
  if (!std::isfinite(problem.target) || problem.target == 0.0) {
    throw InputError(where + ": the target must be finite and non-zero");
  }
  if (!std::isfinite(problem.step_time) || problem.step_time > (m - 2) * problem.sample_time) {
    throw InputError(where + ": the step time must leave at least 2 samples of the response after it");
  }
  ValidateStepRequirements(problem.requirements, where);
  const StepRequirements& r = problem.requirements;
  if (!std::isfinite(r.rise_time) && !std::isfinite(r.settling_time) && !std::isfinite(r.overshoot) &&
      !std::isfinite(r.steady_state_error)) {
    throw InputError(where + ": no finite requirement to meet");
  }
  if (options.max_evaluations < 1) throw InputError(where + ": max_evaluations must be >= 1");
  if (!(options.max_seconds > 0.0)) throw InputError(where + ": max_seconds must be > 0");
  if (options.threads < 1) throw InputError(where + ": threads must be >= 1");
  if (options.method == RequirementMethod::kIsres || options.method == RequirementMethod::kCrs2Local) {
    for (const TuningParameter& p : problem.parameters) {
      if (p.lower <= -kNoBound || p.upper >= kNoBound) {
        throw InputError(where + ": the global method " + ToString(options.method) + " needs finite bounds, and '" +
                         p.name + "' has none");
      }
    }
  }
}

}  // namespace

std::string ToString(RequirementMethod method) {
  switch (method) {
    case RequirementMethod::kCobyla: return "cobyla";
    case RequirementMethod::kBobyqa: return "bobyqa";
    case RequirementMethod::kIsres: return "isres";
    case RequirementMethod::kCrs2Local: return "crs2";
    case RequirementMethod::kIpoptEnvelope: return "ipopt";
  }
  return "unknown";
}

RequirementMethod ParseRequirementMethod(const std::string& name) {
  for (RequirementMethod m : {RequirementMethod::kCobyla, RequirementMethod::kBobyqa, RequirementMethod::kIsres,
                              RequirementMethod::kCrs2Local, RequirementMethod::kIpoptEnvelope}) {
    if (name == ToString(m)) return m;
  }
  throw InputError("unknown requirement method '" + name + "' (expected cobyla, bobyqa, isres, crs2 or ipopt)");
}

RequirementResult SolveRequirements(const RequirementProblem& problem, const RequirementOptions& options) {
  Validate(problem, options);
  Evaluator evaluator(problem, options);
  RequirementResult result;

  result.parameters = InitialValues(problem.parameters);
  result.objective_final = NAN;
  std::vector<double> y;
  if (!evaluator.Simulate(evaluator.z0().data(), y)) {
    result.status = "failed: the response cannot be simulated at the initial parameters";
    result.message = "not started";
    result.objective_initial = NAN;
    result.evaluations = evaluator.evaluations();
    result.wall_s = evaluator.elapsed();
    return result;
  }
  // J₀ first, so that every recorded point, the start included, carries the same objective.
  result.objective_initial = evaluator.Ise(y);
  evaluator.SetInitialIse(result.objective_initial);
  result.initial = evaluator.Record(evaluator.z0().data(), &y).info;

  RunOutcome outcome;
  std::vector<double> z = evaluator.z0();
  switch (options.method) {
    case RequirementMethod::kCobyla:
      outcome = RunNlopt(nlopt::LN_COBYLA, true, false, evaluator.remaining_evaluations(), evaluator, z);
      break;
    case RequirementMethod::kBobyqa:
      outcome = RunNlopt(nlopt::LN_BOBYQA, false, true, evaluator.remaining_evaluations(), evaluator, z);
      break;
    case RequirementMethod::kIsres:
      nlopt::srand(options.seed);
      outcome = RunNlopt(nlopt::GN_ISRES, true, false, evaluator.remaining_evaluations(), evaluator, z);
      break;
    case RequirementMethod::kCrs2Local: {
      nlopt::srand(options.seed);
      const RunOutcome global =
          RunNlopt(nlopt::GN_CRS2_LM, false, true, evaluator.remaining_evaluations() / 2, evaluator, z);
      outcome = global;
      if (!global.failed && evaluator.remaining_evaluations() > 0 && evaluator.remaining_seconds() > 0.0) {
        // Refine from the best point of the global search, which may differ from CRS2's own
        // answer when the penalty hid a feasible point.
        z = evaluator.best()->z;
        const RunOutcome local =
            RunNlopt(nlopt::LN_COBYLA, true, false, evaluator.remaining_evaluations(), evaluator, z);
        outcome = {global.message + "; then " + local.message, local.failed};
      }
      break;
    }
    case RequirementMethod::kIpoptEnvelope:
      outcome = RunIpopt(evaluator, options);
      break;
  }
  result.message = outcome.message;

  const Point best = *evaluator.best();
  result.parameters = evaluator.ToParameters(best.z.data());
  // The report comes from a separate simulation at the returned parameters, not from the
  // optimiser's bookkeeping.
  const bool ok = best.ok && evaluator.Simulate(best.z.data(), y);
  if (ok) {
    result.final = ComputeStepInfo(evaluator.times(), y, problem.target, problem.step_time, problem.requirements.band);
    result.checks = CheckRequirements(result.final, problem.requirements);
    result.objective_final = evaluator.Ise(y);
    result.met =
        std::all_of(result.checks.begin(), result.checks.end(), [](const RequirementCheck& c) { return c.met; });
  }
  if (!ok) {
    result.met = false;
    result.status = "failed: the response cannot be simulated again at the returned parameters";
  } else if (outcome.failed) {
    result.met = false;
    result.status = "failed: " + outcome.message;
  } else {
    result.status = result.met ? "requirements met" : "requirements not met";
  }
  result.evaluations = evaluator.evaluations();
  result.wall_s = evaluator.elapsed();
  return result;
}

}  // namespace derrick::solvers
