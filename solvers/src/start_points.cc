#include "derrick/solvers/start_points.h"

#include <algorithm>

#include "derrick/input_error.h"

namespace derrick::solvers {
namespace {

std::vector<int> FirstPrimes(size_t count) {
  std::vector<int> primes;
  for (int candidate = 2; primes.size() < count; ++candidate) {
    if (std::none_of(primes.begin(), primes.end(), [&](int p) { return candidate % p == 0; })) primes.push_back(candidate);
  }
  return primes;
}

// The radical inverse of `index` in `base`: its digits mirrored about the point, in [0, 1).
double RadicalInverse(int index, int base) {
  double value = 0.0, weight = 1.0 / base;
  for (; index > 0; index /= base, weight /= base) value += weight * (index % base);
  return value;
}

}  // namespace

std::vector<std::vector<double>> SpreadStartPoints(const std::vector<BoundedParameter>& parameters, int count) {
  for (const BoundedParameter& p : parameters) {
    if (!(p.lower > -1e300 && p.upper < 1e300)) {
      throw InputError("parameter '" + p.name + "': spread start points need a finite lower and upper bound");
    }
  }
  const std::vector<int> primes = FirstPrimes(parameters.size());
  std::vector<std::vector<double>> points(static_cast<size_t>(std::max(0, count)));
  for (int k = 0; k < count; ++k) {
    for (size_t i = 0; i < parameters.size(); ++i) {
      const BoundedParameter& p = parameters[i];
      const double u = RadicalInverse(k + 1, primes[i]);
      points[k].push_back(std::clamp(p.lower + u * (p.upper - p.lower), p.lower, p.upper));
    }
  }
  return points;
}

}  // namespace derrick::solvers
