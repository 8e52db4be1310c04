#include "job/solver_spec.h"

namespace derrick::app {

void ReadSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options) {
  const std::optional<JobTable> table = root.OptionalTable("solver");
  if (!table) return;
  const std::string method = table->Choice("method", {"bounded_lm", "ceres_lm"},
                                           solvers::ToString(options->method));
  options->method = method == "ceres_lm" ? solvers::LeastSquaresMethod::kCeresLevenbergMarquardt
                                         : solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt;
  options->optimality_tolerance = table->Positive("optimality_tolerance", options->optimality_tolerance);
}

std::string SolverHelp() {
  return "[solver] (optional; the least-squares engine)\n"
         "  method = \"bounded_lm\" (default: projected Levenberg-Marquardt with active bounds held, a Newton\n"
         "    step on the free gains; reaches optima that sit on the bounds) | \"ceres_lm\" (Ceres's LM, steps\n"
         "    projected onto the bounds; for comparison and unbounded fits)\n"
         "  optimality_tolerance = 1e-8: \"converged\" only when max |projected df/dz| / f <= this, z = p/scale\n"
         "    (the relative change of the cost for a step of one scale unit in a free direction)\n";
}

}  // namespace derrick::app
