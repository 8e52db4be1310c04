#include "derrick/identification/oe_model.h"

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

}  // namespace derrick::identification
