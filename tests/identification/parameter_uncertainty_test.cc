#include "derrick/identification/parameter_uncertainty.h"

#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

using Catch::Matchers::Contains;

// y = a + b·x: the covariance of ordinary least squares is s²·(XᵀX)⁻¹, in closed form.
TEST_CASE("the covariance of a straight-line fit is s²·(XᵀX)⁻¹") {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  const int m = 50;
  std::vector<double> x(m), r(m), jac;
  double sx = 0, sxx = 0;
  for (int k = 0; k < m; ++k) {
    x[k] = 0.1 * k;
    r[k] = noise(rng);  // residuals at the optimum (any values: only Σr² enters)
    jac.push_back(-1.0);
    jac.push_back(-x[k]);  // r = y − a − b·x
    sx += x[k], sxx += x[k] * x[k];
  }
  double ssr = 0;
  for (double v : r) ssr += v * v;
  const double s2 = ssr / (m - 2);
  const double det = m * sxx - sx * sx;  // XᵀX = [m sx; sx sxx]
  const ParameterUncertainty u = EstimateUncertainty({"a", "b"}, {1.0, 2.0}, jac, r);
  CHECK(u.rank == 2);
  CHECK(u.residual_variance == Approx(s2).epsilon(1e-12));
  CHECK(u.covariance[0][0] == Approx(s2 * sxx / det).epsilon(1e-10));
  CHECK(u.covariance[1][1] == Approx(s2 * m / det).epsilon(1e-10));
  CHECK(u.covariance[0][1] == Approx(-s2 * sx / det).epsilon(1e-10));
  CHECK(u.correlation[0][1] == Approx(-sx / std::sqrt(m * sxx)).epsilon(1e-10));
  CHECK(u.lower95[1] == Approx(2.0 - 1.96 * std::sqrt(s2 * m / det)));
}

TEST_CASE("a parameter pair the residuals see only as a product is reported rank-deficient") {
  // r_k = y_k − (p·q)·x_k: ∂r/∂p = −q·x, ∂r/∂q = −p·x, proportional columns.
  const double p = 2.0, q = 3.0;
  std::vector<double> jac, r;
  for (int k = 0; k < 20; ++k) {
    const double x = 1.0 + k;
    jac.push_back(-q * x);
    jac.push_back(-p * x);
    r.push_back(0.01 * std::sin(k));
  }
  const ParameterUncertainty u = EstimateUncertainty({"p", "q"}, {p, q}, jac, r);
  CHECK(u.rank == 1);
  REQUIRE_FALSE(u.warnings.empty());
  CHECK_THAT(u.warnings[0], Contains("rank-deficient") && Contains("'p'") && Contains("'q'"));
  CHECK_FALSE(u.trustworthy());
}

TEST_CASE("a parameter the residuals do not see at all is reported without a 0/0") {
  // A model whose output is 0 whatever its one parameter (a NARX y(t-1) term alone, run from rest):
  // the Jacobian is zero, so is its largest singular value, and the message must not print nan.
  const std::vector<double> jac(10, 0.0), r(10, 0.1);
  const ParameterUncertainty u = EstimateUncertainty({"y(t-1)"}, {0.9}, jac, r);
  CHECK(u.rank == 0);
  bool said = false;
  for (const std::string& w : u.warnings) {
    CHECK(w.find("nan") == std::string::npos);
    said = said || w.find("no parameter changes the residuals") != std::string::npos;
  }
  CHECK(said);
}

TEST_CASE("nearly collinear parameters are warned about") {
  std::vector<double> jac, r;
  for (int k = 0; k < 30; ++k) {
    const double x = 0.1 * k;
    jac.push_back(x);
    jac.push_back(x + 1e-3 * std::cos(7.0 * k));  // almost the same column
    r.push_back(0.01 * std::sin(3.0 * k));
  }
  const ParameterUncertainty u = EstimateUncertainty({"inertia", "stiffness"}, {1.0, 1.0}, jac, r);
  CHECK(u.rank == 2);
  bool collinear = false;
  for (const std::string& w : u.warnings) collinear = collinear || w.find("nearly collinear") != std::string::npos;
  CHECK(collinear);
}

TEST_CASE("parameter uncertainty rejects a problem without degrees of freedom") {
  CHECK_THROWS_AS(EstimateUncertainty({"a", "b"}, {1, 2}, {1, 0, 0, 1}, {0.1, 0.2}), InputError);
}

}  // namespace
}  // namespace derrick::identification
