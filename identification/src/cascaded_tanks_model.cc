// The Jet instantiation of the cascaded-tanks model lives here (greybox_model.h).

#include "derrick/identification/cascaded_tanks_model.h"

#include <cmath>
#include <string>

#include "derrick/scalar.h"

namespace derrick::identification {
namespace {

enum Parameter { kK1 = 0, kK2, kK3, kK4, kK5, kHmax, kYmax, kOffset };

struct CascadedTanks {
  GreyBoxSignature signature() const {
    GreyBoxSignature s;
    s.name = "cascaded_tanks";
    s.states = {{"h1", "V", "upper tank level"}, {"h2", "V", "lower tank level"}};
    s.inputs = {{"u", "V", "pump voltage"}};
    s.parameters = {{"k1", "", "upper outflow"},  {"k2", "", "inflow of the lower tank"},
                    {"k3", "", "lower outflow"},  {"k4", "", "pump gain"},
                    {"k5", "", "fraction of the overflow that reaches the lower tank"},
                    {"hmax", "V", "upper tank's overflow level"},
                    {"ymax", "V", "lower tank's overflow reading"}, {"offset", "V", "sensor offset"}};
    s.outputs = {{"y", "V", "lower tank reading"}};
    return s;
  }

  template <typename T>
  static T Root(const T& h) {
    using std::sqrt;
    return sqrt(ValueOf(h) > 0.001 ? h : T(0.001));
  }

  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    const T net = p[kK4] * T(u[0]) - p[kK1] * Root(x[0]);
    const bool upper_full = !(ValueOf(x[0]) < ValueOf(p[kHmax]));
    xdot[0] = !upper_full ? net : (ValueOf(net) < 0.0 ? net : T(0.0));
    const T inflow2 = p[kK2] * Root(x[0]) - p[kK3] * Root(x[1]) +
                      (!upper_full ? T(0.0) : p[kK5] * (ValueOf(net) > 0.0 ? net : T(0.0)));
    const bool lower_full = !(ValueOf(x[1] + p[kOffset]) < ValueOf(p[kYmax]));
    xdot[1] = !lower_full ? inflow2 : (ValueOf(inflow2) < 0.0 ? inflow2 : T(0.0));
  }

  template <typename T>
  void Outputs(const T* x, const double*, const T* p, T* y) const {
    y[0] = x[1] + p[kOffset];
  }
};

}  // namespace

ExpressionModelSpec CascadedTanksExpressions() {
  ExpressionModelSpec s;
  s.name = "cascaded_tanks (expressions)";
  s.states = {{"h1", "V", ""}, {"h2", "V", ""}};
  s.inputs = {{"u", "V", ""}};
  for (const char* n : {"k1", "k2", "k3", "k4", "k5", "hmax", "ymax", "offset"}) s.parameters.push_back({n, "", ""});
  s.outputs = {{"y", "V", ""}};
  s.definitions = {{"q1", "k1*sqrt(max(h1, 0.001))"},
                   {"net1", "k4*u - q1"},
                   {"net2", "k2*sqrt(max(h1, 0.001)) - k3*sqrt(max(h2, 0.001)) + if(h1 < hmax, 0, k5*max(net1, 0))"}};
  s.derivatives = {"if(h1 < hmax, net1, min(net1, 0))", "if(h2 + offset < ymax, net2, min(net2, 0))"};
  s.output_expressions = {"h2 + offset"};
  return s;
}

std::unique_ptr<GreyBoxModel> MakeCascadedTanksModel() {
  return std::make_unique<GreyBoxModelOf<CascadedTanks>>(CascadedTanks{});
}

}  // namespace derrick::identification
