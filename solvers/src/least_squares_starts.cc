#include "derrick/solvers/least_squares_starts.h"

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
      if (set.parameters.size() != first.size()) {
        throw InputError("multi-start least squares: the parameter sets differ in size, so one start point cannot serve all");
      }
    }
    points = SpreadStartPoints(first, count - 1);  // before any solve: a missing bound is refused at once
  }
  const auto notify = [&](int k) {
    if (on_start) on_start(k);
  };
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
    if (run.solved && run.result.final_cost < out.best.final_cost) {
      out.best = run.result;
      out.best_start = static_cast<int>(out.starts.size());
    }
    out.starts.push_back(std::move(run));
  }
  return out;
}

}  // namespace derrick::solvers
