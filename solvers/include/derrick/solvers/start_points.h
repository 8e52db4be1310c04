#pragma once

// Start points spread over a box, for multi-start least squares (a tune's [solver] starts): the
// points of a Halton sequence (the radical inverses of 1, 2, 3 … in the first primes, one per
// parameter), mapped onto each parameter's [lower, upper]. Deterministic, the same every run, and
// spread evenly in every projection, which pseudo-random points of a small count are not.

#include <vector>

#include "derrick/solvers/bounded_parameter.h"

namespace derrick::solvers {

/// `count` points, each a value per parameter within its bounds: point k (0-based) is Halton index
/// k + 1 (index 0 is the box's lower corner, not a useful start). Throws InputError naming a
/// parameter without both bounds.
std::vector<std::vector<double>> SpreadStartPoints(const std::vector<BoundedParameter>& parameters, int count);

}  // namespace derrick::solvers
