#include "derrick/solvers/bounded_parameter.h"

#include <cmath>
#include <sstream>

#include "derrick/input_error.h"

namespace derrick::solvers {

void ValidateBoundedParameters(const std::vector<BoundedParameter>& parameters, const std::string& where) {
  if (parameters.empty()) throw InputError(where + ": no parameters to tune");
  for (const BoundedParameter& p : parameters) {
    std::ostringstream os;
    os << where << ": parameter '" << p.name << "' ";
    if (!std::isfinite(p.initial) || !std::isfinite(p.lower) || !std::isfinite(p.upper) || !std::isfinite(p.scale)) {
      throw InputError(os.str() + "has a non-finite initial value, bound or scale");
    }
    if (!(p.scale > 0.0)) {
      os << "needs scale > 0, got " << p.scale;
      throw InputError(os.str());
    }
    if (p.lower > p.upper) {
      os << "has lower bound " << p.lower << " > upper bound " << p.upper;
      throw InputError(os.str());
    }
    if (p.initial < p.lower || p.initial > p.upper) {
      os << "starts at " << p.initial << ", outside its bounds [" << p.lower << ", " << p.upper << "]";
      throw InputError(os.str());
    }
  }
}

std::vector<double> InitialValues(const std::vector<BoundedParameter>& parameters) {
  std::vector<double> v;
  v.reserve(parameters.size());
  for (const BoundedParameter& p : parameters) v.push_back(p.initial);
  return v;
}

}  // namespace derrick::solvers
