#include "derrick/identification/oe_model.h"

#include <cmath>

namespace derrick::identification {

void ValidateOeOrders(const OeOrders& o, const std::string& where) {
  if (o.nb < 1 || o.nb > 50) throw InputError(where + ": nb must be an integer in 1..50, got " + std::to_string(o.nb));
  if (o.nf < 0 || o.nf > 50) throw InputError(where + ": nf must be an integer in 0..50, got " + std::to_string(o.nf));
  if (o.nk < 0 || o.nk > 50) throw InputError(where + ": nk must be an integer in 0..50, got " + std::to_string(o.nk));
}

std::vector<double> OeModel::Parameters() const {
  std::vector<double> theta(b);
  theta.insert(theta.end(), f.begin(), f.end());
  return theta;
}

const double* InitialStateOrRest(const std::vector<double>& state, int expected, const std::string& where) {
  if (state.empty()) return nullptr;
  if (static_cast<int>(state.size()) != expected) {
    throw InputError(where + ": initial state of " + std::to_string(state.size()) + " values, expected " +
                     std::to_string(expected));
  }
  for (double v : state) {
    if (!std::isfinite(v)) throw InputError(where + ": the initial state has a non-finite value");
  }
  return state.data();
}

}  // namespace derrick::identification
