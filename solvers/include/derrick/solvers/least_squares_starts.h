#pragma once

// Multi-start least squares: the problem solved from its own initial values, then from points
// spread over the bounds (start_points.h), the lowest end point kept. For costs with many local
// minima (a closed loop with saturation or a learning network), where which minimum a local method
// ends in depends on where it starts; what MATLAB's MultiStart does around lsqnonlin.

#include <functional>
#include <string>
#include <vector>

#include "derrick/solvers/least_squares.h"

namespace derrick::solvers {

struct StartOutcome {
  std::vector<double> initial;  ///< where it started (every parameter set from these values)
  bool solved = false;          ///< false: a scenario cannot be simulated there (note says why)
  std::string note;
  LeastSquaresResult result;
};

struct MultiStartResult {
  /// The lowest final cost among the runs that did not fail (start 0's on a tie; a failed run, whose
  /// derivatives were not finite at its start, wins only if every run failed).
  LeastSquaresResult best;
  int best_start = 0;
  std::vector<StartOutcome> starts;  ///< start 0 is the problem's own initial values
  double wall_s = 0.0;               ///< all the starts together
};

/// `count` ≥ 1 solves with `options`: start 0 from the problem's initial values (its InputError, a
/// start that cannot be simulated, is thrown as from SolveLeastSquares), starts 1 … count − 1 from
/// SpreadStartPoints of the first parameter set's bounds, applied to every parameter set (a
/// spread start that cannot be simulated is reported and skipped). on_start(k), if given, is
/// called before start k. Throws InputError for count < 1 or, with count > 1, a parameter without
/// both bounds or parameter sets of different sizes or bounds. Under an MPI launch every rank must make the
/// same call (each solve is distributed as options.distribute says).
MultiStartResult SolveLeastSquaresFromStarts(LeastSquaresProblem problem, const LeastSquaresOptions& options, int count,
                                             const std::function<void(int)>& on_start = {});

}  // namespace derrick::solvers
