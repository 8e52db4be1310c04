#pragma once

// Reproducible test signals for the identification tests. Both draw on std::mt19937's raw output,
// which the standard fixes exactly (its distributions are implementation-defined), so the data,
// and the numbers the tests assert on them, are the same with every standard library.

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace derrick::testing {

/// ±1 held for `hold` samples, a fresh random sign at each hold boundary (a random binary signal;
/// hold = 1 is white). The sign is the top bit of the generator's output.
inline std::vector<double> RandomBinary(int n, int hold, unsigned seed) {
  std::mt19937 g(seed);
  std::vector<double> u(static_cast<size_t>(n));
  double v = 1.0;
  for (int t = 0; t < n; ++t) {
    if (t % hold == 0) v = (g() >> 31) != 0u ? 1.0 : -1.0;
    u[static_cast<size_t>(t)] = v;
  }
  return u;
}

/// Gaussian samples of standard deviation sd by Box–Muller.
inline std::vector<double> GaussianNoise(size_t n, double sd, unsigned seed) {
  std::mt19937 g(seed);
  const auto uniform = [&g] { return (static_cast<double>(g()) + 0.5) / 4294967296.0; };
  std::vector<double> e(n);
  for (size_t t = 0; t < n; t += 2) {
    const double r = sd * std::sqrt(-2.0 * std::log(uniform())), phi = 2.0 * M_PI * uniform();
    e[t] = r * std::cos(phi);
    if (t + 1 < n) e[t + 1] = r * std::sin(phi);
  }
  return e;
}

}  // namespace derrick::testing
