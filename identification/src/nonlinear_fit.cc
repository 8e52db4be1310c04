#include "derrick/identification/nonlinear_fit.h"

#include <cmath>
#include <limits>

#include "derrick/identification/denominator.h"
#include "derrick/input_error.h"
#include "nonlinear_fit_inputs.h"

namespace derrick::identification {

void ValidateNonlinearFitOptions(const NonlinearFitOptions& o) {
  if (o.init_samples < 0) throw InputError("nonlinear fit: init_samples must be >= 0");
  if (o.max_iterations < 1) throw InputError("nonlinear fit: max_iterations must be >= 1");
  if (o.starts < 1) throw InputError("nonlinear fit: starts must be >= 1");
  if (o.threads < 1) throw InputError("nonlinear fit: threads must be >= 1");
}

namespace internal {

void ValidateData(const Experiments& u, const Experiments& y, int init) {
  if (u.empty()) throw InputError("nonlinear fit: no experiment");
  if (u.size() != y.size()) {
    throw InputError("nonlinear fit: " + std::to_string(u.size()) + " input and " + std::to_string(y.size()) +
                     " output experiments; they must pair up");
  }
  for (size_t e = 0; e < u.size(); ++e) {
    const std::string where = "nonlinear fit: experiment " + std::to_string(e);
    if (u[e].size() != y[e].size()) {
      throw InputError(where + ": input has " + std::to_string(u[e].size()) + " samples, output " +
                       std::to_string(y[e].size()));
    }
    if (static_cast<int>(u[e].size()) <= init) {
      throw InputError(where + ": " + std::to_string(u[e].size()) + " samples, not more than init_samples = " +
                       std::to_string(init));
    }
    if (u[e].size() > static_cast<size_t>(std::numeric_limits<int>::max())) throw InputError(where + ": too many samples");
    for (size_t t = 0; t < u[e].size(); ++t) {
      if (!std::isfinite(u[e][t]) || !std::isfinite(y[e][t])) {
        throw InputError(where + ": sample " + std::to_string(t) + " is not finite");
      }
    }
  }
}


std::vector<double> OeTheta(const OeModel& model, const OeOrders& orders, const std::string& what) {
  if (model.orders.nb != orders.nb || model.orders.nf != orders.nf || model.orders.nk != orders.nk ||
      static_cast<int>(model.b.size()) != orders.nb || static_cast<int>(model.f.size()) != orders.nf) {
    throw InputError("nonlinear fit: " + what + " does not have the orders of the spec");
  }
  std::vector<double> theta = model.Parameters();
  for (double p : theta) {
    if (!std::isfinite(p)) throw InputError("nonlinear fit: " + what + " has a non-finite parameter");
  }
  return theta;
}

void CheckStable(const OeOrders& o, const std::vector<double>& theta, const std::string& what) {
  if (!IsStableDenominator(theta.data() + o.nb, o.nf)) {
    throw InputError("nonlinear fit: " + what + " has a root of F on or outside the unit circle");
  }
}

}  // namespace internal
}  // namespace derrick::identification
