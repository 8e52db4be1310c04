#pragma once

// The formulation of requirement tuning (requirement_tuner.h), shared by its backends (NLopt and
// Ipopt, requirement_backends.h): the optimiser's variable z = p/scale, the objective J/J₀, the
// requirement functions g_i with their finite stand-ins, and the record of the best point evaluated.
// The backends only ask it for values at z; the choice of the returned point is its (Better).

#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "derrick/solvers/requirement_tuner.h"

namespace derrick::solvers {

// A failed simulation must look worse than any the optimisers would accept, yet stay finite so
// that COBYLA's linear and BOBYQA's quadratic models survive the point.
constexpr double kRequirementFailedObjective = 1e4;
constexpr double kRequirementFailedViolation = 100.0;
constexpr double kRequirementPenaltyWeight = 100.0;  // μ of the penalised objective (kBobyqa, kCrs2Local)

/// One evaluated parameter point, in the optimiser's variable z.
struct RequirementPoint {
  std::vector<double> z;
  bool ok = false;
  double ise = NAN;
  double objective = kRequirementFailedObjective;  ///< J/J₀
  std::vector<double> g;                           ///< one per finite requirement
  double worst = kRequirementFailedViolation;      ///< max(0, max g)
  StepInfo info;

  bool feasible() const { return ok && worst <= 0.0; }
  /// J/J₀ + μ·Σ max(0, g_i)².
  double penalised() const;
};

/// Feasible beats infeasible; among feasible the smaller ISE; among infeasible the smaller worst
/// violation. This is the order the thesis's requirements impose: meeting them comes first.
bool Better(const RequirementPoint& a, const RequirementPoint& b);

/// Simulates the response, reads it as the optimisers need it, and keeps the best point. Holds all
/// the run's mutable state; one per SolveRequirements call, used from one thread. Keeps references
/// to the problem and the options: they must outlive it.
class RequirementEvaluator final {
 public:
  RequirementEvaluator(const RequirementProblem& problem, const RequirementOptions& options);

  int num_parameters() const { return static_cast<int>(z0_.size()); }
  int num_requirements() const { return static_cast<int>(requirements_.size()); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }
  const std::vector<double>& z0() const { return z0_; }
  const std::vector<double>& times() const { return t_; }
  const RequirementProblem& problem() const { return problem_; }

  /// p = scale·z, clamped onto the bounds (the round-off of scale·(bound/scale)).
  std::vector<double> ToParameters(const double* z) const;

  /// Simulates at z in double, unless z is the point simulated last (NLopt asks for the objective
  /// and then the constraints at the same point).
  const RequirementPoint& At(const double* z);

  /// One counted double simulation at z, without recording it. False when the response cannot be
  /// simulated or is not finite.
  bool Simulate(const double* z, std::vector<double>& y);

  /// J = Σ h·(r_k − y_k)², the ISE by the rectangle rule (as metrics::PerformanceAccumulator).
  double Ise(const std::vector<double>& y) const;

  /// Reads a response simulated at z (by At, or by the Jet passes of the Ipopt method); nullptr
  /// when the simulation failed.
  const RequirementPoint& Record(const double* z, const std::vector<double>* y);

  /// J₀, the normaliser of the objective: set once from the start.
  void SetInitialIse(double ise) { ise0_ = ise > 0.0 ? ise : 1.0; }
  double initial_ise() const { return ise0_; }
  /// The reference of the ISE: 0 before the step, the target from it on.
  double reference(size_t k) const { return t_[k] >= problem_.step_time ? problem_.target : 0.0; }
  void CountEvaluations(int n) { evaluations_ += n; }
  int evaluations() const { return evaluations_; }
  int remaining_evaluations() const { return options_.max_evaluations - evaluations_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  double remaining_seconds() const { return options_.max_seconds - elapsed(); }
  const std::optional<RequirementPoint>& best() const { return best_; }

 private:
  using Clock = std::chrono::steady_clock;
  enum class Characteristic { kRiseTime, kSettlingTime, kOvershoot, kSteadyStateError };
  struct Requirement {
    Characteristic characteristic;
    double bound;
  };

  RequirementPoint Assess(const std::vector<double>* y) const;

  const RequirementProblem& problem_;
  const RequirementOptions& options_;
  Clock::time_point start_;
  std::vector<double> t_;
  std::vector<Requirement> requirements_;
  std::vector<double> lower_, upper_, z0_;
  double ise0_ = 1.0;
  int evaluations_ = 0;
  std::optional<RequirementPoint> last_, best_;
};

}  // namespace derrick::solvers
