#pragma once

// The excitation of the NARX tests: n samples uniform on [−1, 1) from std::mt19937(seed), the
// same sequence on every platform (the generator's output is specified; the division is exact).

#include <random>
#include <vector>

namespace derrick::identification::testing {

inline std::vector<double> UniformInput(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::vector<double> u(n);
  for (double& v : u) v = 2.0 * (static_cast<double>(gen()) / 4294967296.0) - 1.0;
  return u;
}

}  // namespace derrick::identification::testing
