// OE with known poles (OeFitOptions::known_poles): an integrating plant, which a stable OE block
// cannot hold, fitted with its pole at z = 1 given.

#include <algorithm>
#include <complex>
#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

TEST_CASE("OE with a known pole at z = 1 fits an integrating plant and keeps the pole", "[identification][oe]") {
  // y = (0.1 + 0.05 q⁻¹) q⁻¹ / ((1 − q⁻¹)(1 − 0.5 q⁻¹)) u: F = 1 − 1.5 q⁻¹ + 0.5 q⁻².
  OeModel truth;
  truth.orders = {2, 2, 1};
  truth.b = {0.1, 0.05};
  truth.f = {-1.5, 0.5};
  const int n = 1000;
  std::mt19937 gen(5);
  std::normal_distribution<double> noise(0.0, 1e-3);
  auto record = [&](unsigned seed) {
    std::mt19937 g(seed);
    Experiment e;
    e.u.resize(n);
    for (double& v : e.u) v = 2.0 * (static_cast<double>(g()) / 4294967296.0) - 1.0;
    e.y = SimulateModel(truth, e.u);
    for (double& v : e.y) v += noise(gen);
    return e;
  };
  const Experiment est = record(1), val = record(2);
  OeFitOptions o;
  o.starts = 2;
  o.known_poles = {1.0};
  const OeFitResult fit = FitOe({2, 2, 1}, {est}, 1.0, o);
  REQUIRE(fit.status != solvers::SolverStatus::kFailed);
  CHECK(fit.stable);  // F̃ = 1 − 0.5 q⁻¹
  CHECK(fit.model.f[0] == Approx(-1.5).margin(1e-3));
  CHECK(fit.model.f[1] == Approx(0.5).margin(1e-3));
  CHECK(fit.model.b[0] == Approx(0.1).margin(1e-3));
  CHECK(fit.model.b[1] == Approx(0.05).margin(1e-3));
  // The pole stays exactly at 1: F(1) = 0.
  CHECK(std::abs(1.0 + fit.model.f[0] + fit.model.f[1]) < 1e-12);
  CHECK(FitPercent(val.y, SimulateModel(fit.model, val.u)) > 99.0);
  // Without it the fit ends on the stability boundary (oe_fit.h, 2.): a pole within rounding of 1,
  // never on it, which the continuous form and a controller design then take as a slow stable pole.
  OeFitOptions plain = o;
  plain.known_poles.clear();
  const OeFitResult stable_only = FitOe({2, 2, 1}, {est}, 1.0, plain);
  CHECK(stable_only.stable);
  const std::complex<double> disc = std::sqrt(std::complex<double>(
      stable_only.model.f[0] * stable_only.model.f[0] - 4.0 * stable_only.model.f[1]));
  const double radius = std::max(std::abs((-stable_only.model.f[0] + disc) / 2.0),
                                  std::abs((-stable_only.model.f[0] - disc) / 2.0));  // z² + f1 z + f2
  INFO("the unconstrained fit's largest pole radius: " << radius);
  CHECK(radius < 1.0);
  CHECK(radius > 1.0 - 1e-3);

  o.known_poles = {1.0, 1.0, 1.0};
  CHECK_THROWS_WITH(FitOe({2, 2, 1}, {est}, 1.0, o), Catch::Contains("3 known poles for nf = 2"));
}


// The input of an integrating plant measured with an offset (a torque about its holding value, a
// record detrended by its own mean): the integrator would turn it into a drift; the fit estimates it.
TEST_CASE("OE with a known pole at z = 1 estimates the input's offset", "[identification][oe]") {
  OeModel truth;
  truth.orders = {2, 2, 1};
  truth.b = {0.1, 0.05};
  truth.f = {-1.5, 0.5};
  truth.input_offset = 0.05;  // the plant sees u − 0.05
  const int n = 1000;
  std::mt19937 g(7);
  Experiment e;
  e.u.resize(n);
  for (double& v : e.u) v = 2.0 * (static_cast<double>(g()) / 4294967296.0) - 1.0;
  e.y = SimulateModel(truth, e.u);
  OeFitOptions o;
  o.known_poles = {1.0};
  const OeFitResult fit = FitOe({2, 2, 1}, {e}, 1.0, o);
  CHECK(fit.model.input_offset == Approx(0.05).margin(1e-4));
  CHECK(fit.model.f[0] == Approx(-1.5).margin(1e-3));
  CHECK(fit.model.b[0] == Approx(0.1).margin(1e-3));
  CHECK(FitPercent(e.y, SimulateModel(fit.model, e.u)) > 99.0);
}

}  // namespace
}  // namespace derrick::identification
