#include "job/solver_spec.h"

#include "derrick/number_format.h"

namespace derrick::app {

void ReadSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options) {
  const std::optional<JobTable> table = root.OptionalTable("solver");
  if (!table) return;
  const std::string method = table->Choice("method", {"bounded_lm", "ceres_lm"},
                                           solvers::ToString(options->method));
  options->method = method == "ceres_lm" ? solvers::LeastSquaresMethod::kCeresLevenbergMarquardt
                                         : solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt;
  options->optimality_tolerance = table->Positive("optimality_tolerance", options->optimality_tolerance);
  // The measure is relative to the cost: at 0.1 a gradient a tenth of the cost per scale passes, and
  // beyond it "converged" says nothing (1e300 made every start converged).
  if (options->optimality_tolerance > 0.1) {
    table->Fail("optimality_tolerance", "is relative to the cost: expected at most 0.1 (default 1e-8), got " +
                                            FormatNumber(options->optimality_tolerance, 6));
  }
}

void ReadTuneSolverOptions(const JobTable& root, solvers::LeastSquaresOptions* options, int* starts) {
  ReadSolverOptions(root, options);
  *starts = 1;
  const std::optional<JobTable> table = root.OptionalTable("solver");
  if (!table) return;
  const std::string polish = table->Choice("polish", {"none", "bobyqa"}, "none");
  if (polish == "bobyqa") {
    if (options->method != solvers::LeastSquaresMethod::kBoundedLevenbergMarquardt) {
      table->Fail("polish", "a polish follows method = \"bounded_lm\" only");
    }
    const int64_t evaluations = table->Integer("polish_evaluations", 200);
    if (evaluations < 1 || evaluations > 1000000) table->Fail("polish_evaluations", "must be an integer from 1 to 1000000");
    options->polish_evaluations = static_cast<int>(evaluations);
  } else if (table->Has("polish_evaluations")) {
    table->Fail("polish_evaluations", "applies with polish = \"bobyqa\" only");
  }
  const int64_t n = table->Integer("starts", 1);
  if (n < 1 || n > 1000) table->Fail("starts", "must be an integer from 1 to 1000");
  *starts = static_cast<int>(n);
}

std::string SolverHelp(bool tune_keys) {
  std::string help =
      "[solver] (optional; the least-squares engine)\n"
      "  method = \"bounded_lm\" (default: projected Levenberg-Marquardt with active bounds held, a Newton\n"
      "    step on the free gains; reaches optima that sit on the bounds) | \"ceres_lm\" (Ceres's LM, steps\n"
      "    projected onto the bounds; for comparison and unbounded fits)\n"
      "  optimality_tolerance = 1e-8 (at most 0.1): \"converged\" only when max |projected df/dz| / f <= this,\n"
      "    z = p/scale (the relative change of the cost for a step of one scale unit in a free direction)\n";
  if (!tune_keys) return help;
  return help +
         "  polish = \"none\" (default) | \"bobyqa\": when bounded_lm ends short of that tolerance, go on from its\n"
         "    end point with BOBYQA (derivative-free, same bounds), for costs that are not smooth at the scale\n"
         "    of a step (a learning network in the loop); polish_evaluations = 200 simulations at most\n"
         "  starts = 1: solve from this many start points, the job's gains and starts - 1 points spread over\n"
         "    the bounds (a Halton sequence, the same every run); the lowest end point is the result, every\n"
         "    start is reported (summary.json solver.starts, report.md); meant for costs with many local\n"
         "    minima (a saturating loop, a learning network); at most 1000\n";
}

}  // namespace derrick::app
