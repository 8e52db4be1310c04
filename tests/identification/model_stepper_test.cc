// The identified models run one sample at a time (identification/model_stepper.h), the plant of a
// loop closed around a NARX, nonlinear state-space, HW or WH model (issue 17, item 5): fed the same
// inputs, each stepper gives its model's own free-run simulation from rest, bit for bit in double
// and to round-off in the value part of a Jet, and the Jet's derivative is the derivative of that simulation
// with respect to an input sample (central differences).

#include <cmath>
#include <functional>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/model_stepper.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

using Jet = solvers::TuningJet;

std::vector<double> Excitation(int n) {
  std::vector<double> u(n);
  for (int t = 0; t < n; ++t) u[t] = 0.8 * std::sin(0.05 * t) + 0.5 * std::sin(0.31 * t + 1.0) + 0.2 * std::sin(1.7 * t);
  return u;
}

template <typename T, class Model>
std::vector<T> Stepped(const Model& m, const std::vector<T>& u) {
  auto s = StartSampled<T>(m);
  std::vector<T> y;
  for (const T& v : u) {
    y.push_back(s->Output());  // ŷ(k) before u(k): the model's delay
    s->Advance(v);
  }
  return y;
}

// Stepped(model) == reference exactly; the Jet's values too; and d ŷ(k) / d u(j), seeded in the
// Jet, agrees with central differences of the double stepper.
template <class Model>
void CheckStepper(const Model& m, const std::function<std::vector<double>(const std::vector<double>&)>& reference) {
  const std::vector<double> u = Excitation(300);
  const std::vector<double> expected = reference(u);
  const std::vector<double> y = Stepped<double>(m, u);
  REQUIRE(y.size() == expected.size());
  for (size_t k = 0; k < y.size(); ++k) {
    INFO("sample " << k);
    REQUIRE(std::isfinite(expected[k]));
    CHECK(y[k] == expected[k]);
  }
  // Derivatives with respect to u(40) and u(120) (Jet components 0 and 1).
  std::vector<Jet> uj;
  for (double v : u) uj.push_back(Jet(v));
  uj[40].v[0] = 1.0;
  uj[120].v[1] = 1.0;
  const std::vector<Jet> yj = Stepped<Jet>(m, uj);
  for (int c = 0; c < 2; ++c) {
    const int j = c == 0 ? 40 : 120;
    const double h = 1e-6;
    std::vector<double> up = u, um = u;
    up[j] += h;
    um[j] -= h;
    const std::vector<double> yp = Stepped<double>(m, up), ym = Stepped<double>(m, um);
    double diff = 0.0, norm = 0.0;
    for (size_t k = 0; k < y.size(); ++k) {
      // The Jet's value is the same arithmetic, to round-off (the compiler fuses multiply-adds differently).
      CHECK(yj[k].a == Approx(y[k]).epsilon(1e-12).margin(1e-15));
      const double fd = (yp[k] - ym[k]) / (2 * h);
      diff += std::pow(fd - yj[k].v[c], 2);
      norm += std::pow(yj[k].v[c], 2);
      if (static_cast<int>(k) <= j) CHECK(yj[k].v[c] == 0.0);  // causal, at least one sample of delay
    }
    REQUIRE(norm > 0.0);
    CHECK(std::sqrt(diff / norm) < 1e-6);
  }
}

TEST_CASE("a NARX model stepped sample by sample is its free-run simulation", "[identification][stepper]") {
  NarxModel m;
  m.orders = {2, 2, 1};  // φ = [y(t−1), y(t−2), u(t−1), u(t−2)]
  m.terms = {{}, {0}, {1}, {2}, {3}, {0, 2}, {2, 2, 2}};
  m.theta = {0.01, 1.2, -0.45, 0.3, 0.1, -0.2, -0.05};
  m.sample_time = 0.02;
  CheckStepper(m, [&](const std::vector<double>& u) { return Simulate(m, u); });
}

TEST_CASE("Hammerstein-Wiener and Wiener-Hammerstein models stepped sample by sample are their free runs",
          "[identification][stepper]") {
  HammersteinWienerModel hw;
  hw.input = Nonlinearity::PiecewiseLinear({-1.0, -0.2, 0.4, 1.0});
  hw.input_params = {-0.9, -0.3, 0.5, 1.1};
  hw.orders = {2, 2, 1};
  hw.oe_params = {0.12, 0.08, -1.5, 0.7};
  hw.output = Nonlinearity::Polynomial(2);
  hw.output_params = {0.1, 1.0, 0.5};
  CheckStepper(hw, [&](const std::vector<double>& u) { return Simulate(hw, u); });

  WienerHammersteinModel wh;  // the second block without delay: the first one's delay is the model's
  wh.first_orders = {1, 1, 1};
  wh.first_params = {0.3, -0.7};
  wh.nonlinearity = Nonlinearity::SigmoidNetwork(1, -1, 1);
  wh.nonlinearity_params = {0.0, 0.5, 1.5, 2.0, 0.1};
  wh.second_orders = {2, 1, 0};
  wh.second_params = {1.0, 0.6, -0.2};
  CheckStepper(wh, [&](const std::vector<double>& u) { return Simulate(wh, u); });
  wh.first_orders.nk = 0;  // and the other way round: the second block's delay
  wh.second_orders.nk = 1;
  CheckStepper(wh, [&](const std::vector<double>& u) { return Simulate(wh, u); });
}

TEST_CASE("a nonlinear state-space model stepped sample by sample is its free run", "[identification][stepper]") {
  NonlinearStateSpaceModel m;
  m.SetStructure(2, 1, 1, 2, 2, false);
  m.theta.assign(m.num_parameters(), 0.0);
  const std::vector<double> linear = {1.5, -0.7, 1.0, 0.0, 0.5, 0.0, 1.0, 0.0};  // A, B, C: poles 0.75 ± 0.37i
  std::copy(linear.begin(), linear.end(), m.theta.begin());
  m.theta[m.offset_e() + 0] = -0.03;  // ζ: −0.03·x1² + 0.05·x1·u in the first state
  m.theta[m.offset_e() + 2] = 0.05;
  m.theta[m.offset_state_bias()] = 0.01;
  m.theta[m.offset_output_bias()] = -0.02;
  // η of the states only (the input's monomials of the output polynomial are dropped: they would be feedthrough).
  std::vector<NarxTerm> output_terms;
  for (const NarxTerm& t : m.output_terms) {
    bool input = false;
    for (int q : t) input = input || q >= m.states;
    if (!input) output_terms.push_back(t);
  }
  const int removed = static_cast<int>(m.output_terms.size() - output_terms.size());
  m.output_terms = output_terms;
  m.theta.resize(m.theta.size() - removed);
  m.theta[m.offset_f()] = 0.04;  // 0.04·x1²
  m.u_mean = {0.1};
  m.u_scale = {2.0};
  m.y_mean = {0.3};
  m.y_scale = {0.5};
  ValidateNonlinearStateSpaceModel(m, "test");
  CheckStepper(m, [&](const std::vector<double>& u) { return Simulate(m, MimoRecord{{u}, {}})[0]; });
}

TEST_CASE("models whose output reads the same sample's input are refused as sampled plants", "[identification][stepper]") {
  NarxModel narx;
  narx.orders = {1, 1, 0};
  narx.terms = {{0}, {1}};
  narx.theta = {0.5, 1.0};
  CHECK_THAT(WhyNotSampledPlant(narx), Catch::Contains("nk = 0"));
  narx.orders.nk = 1;
  CHECK(WhyNotSampledPlant(narx).empty());
  narx.orders.outputs = 2;  // a MIMO NARX: not one torque to one speed
  CHECK_THAT(WhyNotSampledPlant(narx), Catch::Contains("2 outputs"));

  HammersteinWienerModel hw;
  hw.orders = {1, 1, 0};
  CHECK_THAT(WhyNotSampledPlant(hw), Catch::Contains("nk = 0"));
  WienerHammersteinModel wh;
  wh.first_orders = {1, 1, 0};
  wh.second_orders = {1, 1, 0};
  CHECK_THAT(WhyNotSampledPlant(wh), Catch::Contains("both blocks"));

  NonlinearStateSpaceModel ss;
  ss.SetStructure(2, 1, 1, 2, 2, false);  // η holds x·u and u² monomials
  CHECK_THAT(WhyNotSampledPlant(ss), Catch::Contains("output polynomial"));
  ss.SetStructure(2, 1, 1, 2, 1, true);
  CHECK_THAT(WhyNotSampledPlant(ss), Catch::Contains("feedthrough"));
  ss.SetStructure(2, 2, 1, 2, 1, false);
  CHECK_THAT(WhyNotSampledPlant(ss), Catch::Contains("2 inputs"));
  ss.SetStructure(2, 1, 1, 2, 1, false);
  CHECK(WhyNotSampledPlant(ss).empty());
}

}  // namespace
}  // namespace derrick::identification
