#include "derrick/solvers/least_squares_starts.h"

#include <chrono>

#include "derrick/input_error.h"
#include "derrick/solvers/start_points.h"

namespace derrick::solvers {

MultiStartResult SolveLeastSquaresFromStarts(LeastSquaresProblem problem, const LeastSquaresOptions& options, int count,
                                             const std::function<void(int)>& on_start) {
  if (count < 1) throw InputError("multi-start least squares: the number of starts must be >= 1");
  if (problem.parameter_sets.empty()) throw InputError("least-squares problem: no parameter set");
  const std::vector<BoundedParameter>& first = problem.parameter_sets.front().parameters;
  std::vector<std::vector<double>> points;
  if (count > 1) {
    for (const ParameterSet& set : problem.parameter_sets) {
      bool alike = set.parameters.size() == first.size();
      for (size_t i = 0; alike && i < first.size(); ++i) {
        alike = set.parameters[i].lower == first[i].lower && set.parameters[i].upper == first[i].upper;
      }
      if (!alike) {
        throw InputError("multi-start least squares: the parameter sets differ in size or bounds, so one start point "
                         "cannot serve all");
      }
    }
    points = SpreadStartPoints(first, count - 1);  // before any solve: a missing bound is refused at once
  }
  const auto notify = [&](int k) {
    if (on_start) on_start(k);
  };
  const auto began = std::chrono::steady_clock::now();
  MultiStartResult out;
  notify(0);
  StartOutcome own{InitialValues(first), true, "", SolveLeastSquares(problem, options)};
  out.best = own.result;
  out.starts.push_back(std::move(own));
  for (size_t k = 0; k < points.size(); ++k) {
    notify(static_cast<int>(k) + 1);
    for (ParameterSet& set : problem.parameter_sets) {
      for (size_t i = 0; i < set.parameters.size(); ++i) set.parameters[i].initial = points[k][i];
    }
    StartOutcome run{points[k], false, "", {}};
    try {
      run.result = SolveLeastSquares(problem, options);
      run.solved = true;
    } catch (const InputError& e) {
      run.note = e.what();
    }
    // A run that failed (its derivatives not finite at its start) ends where it began: any run
    // that did not fail is preferred to it, whatever the costs.
    const bool best_failed = out.best.status == SolverStatus::kFailed;
    const bool run_failed = run.result.status == SolverStatus::kFailed;
    if (run.solved && ((best_failed && !run_failed) ||
                       (best_failed == run_failed && run.result.final_cost < out.best.final_cost))) {
      out.best = run.result;
      out.best_start = static_cast<int>(out.starts.size());
    }
    out.starts.push_back(std::move(run));
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  return out;
}

}  // namespace derrick::solvers
