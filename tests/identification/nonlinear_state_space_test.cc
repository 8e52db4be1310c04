// Polynomial nonlinear state-space models (nonlinear_state_space.h) and their fit
// (nonlinear_state_space_fit.h): a simulated PNLSS system is recovered from its linear start, and a
// known 2 × 2 linear system from MIMO data.

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

std::vector<double> Noise(int n, double sigma, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> d(0.0, sigma);
  std::vector<double> v(n);
  for (double& x : v) x = d(gen);
  return v;
}

// A random-phase multisine-like input: a sum of sines, deterministic.
std::vector<double> Excitation(int n, double phase) {
  std::vector<double> u(n);
  for (int t = 0; t < n; ++t) {
    u[t] = std::sin(0.031 * t + phase) + 0.6 * std::sin(0.173 * t + 2 * phase) + 0.4 * std::sin(0.57 * t + 3 * phase);
  }
  return u;
}

// x(k+1) = A x + B u + E ζ(x, u), ζ the degree-2 monomials of [x1, x2, u]; y = C x.
NonlinearStateSpaceModel TrueSystem() {
  NonlinearStateSpaceModel m;
  m.SetStructure(2, 1, 1, 2, 1, false);
  std::vector<double>& th = m.theta;
  th = {1.5, -0.7, 1.0, 0.0,  // A (row-major): poles 0.75 ± 0.37i
        0.5, 0.0,             // B
        1.0, 0.0};            // C
  th.resize(m.num_parameters(), 0.0);
  // E's row 0: −0.03·x1² + 0.05·x1·u (monomials in order {0,0},{0,1},{0,2},{1,1},{1,2},{2,2}).
  th[m.offset_e() + 0] = -0.03;
  th[m.offset_e() + 2] = 0.05;
  return m;
}

MimoRecord Record(const NonlinearStateSpaceModel& m, std::vector<double> u, double noise, unsigned seed) {
  for (double& v : u) v *= 0.3;  // x1 within about ±1.5, far from the unstable fixed point at −6.7
  MimoRecord r{{u}, {}};
  r.y = Simulate(m, r);
  for (double v : r.y[0]) REQUIRE(std::isfinite(v));
  const std::vector<double> v = Noise(static_cast<int>(u.size()), noise, seed);
  for (size_t t = 0; t < u.size(); ++t) r.y[0][t] += v[t];
  return r;
}

double ErrorPercent(const std::vector<double>& y_hat, const std::vector<double>& y) {
  double e = 0.0, p = 0.0, mean = 0.0;
  for (double v : y) mean += v / y.size();
  for (size_t t = 0; t < y.size(); ++t) e += (y_hat[t] - y[t]) * (y_hat[t] - y[t]), p += (y[t] - mean) * (y[t] - mean);
  return 100.0 * std::sqrt(e / p);
}

TEST_CASE("A simulated PNLSS system is recovered from its linear start", "[identification][nlss]") {
  const NonlinearStateSpaceModel truth = TrueSystem();
  const MimoRecord est = Record(truth, Excitation(3000, 0.0), 0.01, 3);
  const MimoRecord val = Record(truth, Excitation(2000, 1.3), 0.0, 4);
  NonlinearStateSpaceSpec spec;
  spec.states = 2;
  spec.state_degree = 2;
  spec.output_degree = 1;
  spec.offsets = true;  // normalisation moves the operating point: the quadratic term then needs constants
  NonlinearFitOptions o;
  o.max_iterations = 200;
  const NonlinearStateSpaceFit fit = FitNonlinearStateSpace(spec, {est}, o);
  REQUIRE(fit.status != solvers::SolverStatus::kFailed);
  // The stages lower the free-run cost in turn.
  CHECK(fit.linear_cost <= fit.start_cost);
  CHECK(fit.final_cost < 0.1 * fit.linear_cost);
  const double nonlinear_error = ErrorPercent(Simulate(fit.model, val)[0], val.y[0]);
  const double linear_error = ErrorPercent(Simulate(fit.linear, val)[0], val.y[0]);
  INFO("validation error: PNLSS " << nonlinear_error << " %, linear " << linear_error << " %; " << ToString(fit.status) << " after " << fit.iterations << ": " << fit.termination);
  CHECK(nonlinear_error < 1.0);
  CHECK(linear_error > 5.0 * nonlinear_error);
  CHECK(SpectralRadiusOfA(fit.model, fit.model.theta.data()) < 1.0);
  CHECK(fit.uncertainty.names.front() == "A[0,0]");
}

TEST_CASE("A known 2 x 2 linear system is recovered from MIMO data", "[identification][nlss]") {
  // Two decoupled-in-the-states second-order outputs, each driven by both inputs.
  NonlinearStateSpaceModel truth;
  truth.SetStructure(4, 2, 2, 1, 1, false);
  truth.theta = {1.2, -0.5, 0, 0,  0, 0, 0, 0,  0, 0, 0.9, -0.3,  0, 0, 0, 0,  // A: rows 0, 2 (companions)
                 0, 0, 0, 0, 0, 0, 0, 0};
  truth.theta.resize(truth.num_parameters(), 0.0);
  // Companion blocks: rows 0-1 states 0-1, rows 2-3 states 2-3 (A[0,1] = 1 and A[2,3] = 1 as shifts).
  auto A = [&](int i, int j) -> double& { return truth.theta[i * 4 + j]; };
  A(0, 0) = 1.2, A(0, 1) = 1.0, A(1, 0) = -0.5, A(1, 1) = 0.0;
  A(2, 2) = 0.9, A(2, 3) = 1.0, A(3, 2) = -0.3, A(3, 3) = 0.0;
  A(0, 2) = 0.0;
  auto B = [&](int i, int j) -> double& { return truth.theta[truth.offset_b() + i * 2 + j]; };
  B(0, 0) = 0.4, B(0, 1) = 0.1, B(1, 0) = 0.2, B(1, 1) = -0.1, B(2, 0) = -0.2, B(2, 1) = 0.5, B(3, 0) = 0.0, B(3, 1) = 0.2;
  auto C = [&](int i, int j) -> double& { return truth.theta[truth.offset_c() + i * 4 + j]; };
  C(0, 0) = 1.0, C(1, 2) = 1.0;
  MimoRecord est{{Excitation(4000, 0.0), Excitation(4000, 2.1)}, {}};
  est.y = Simulate(truth, est);
  for (int j = 0; j < 2; ++j) {
    const std::vector<double> v = Noise(4000, 0.005, 10 + j);
    for (int t = 0; t < 4000; ++t) est.y[j][t] += v[t];
  }
  NonlinearStateSpaceSpec spec;
  spec.states = 4;
  spec.state_degree = 1;
  spec.output_degree = 1;
  const NonlinearStateSpaceFit fit = FitNonlinearStateSpace(spec, {est}, NonlinearFitOptions{});
  REQUIRE(fit.status != solvers::SolverStatus::kFailed);
  // The static gains C (I − A)⁻¹ B in the signals' units, against the truth's.
  auto gains = [](const NonlinearStateSpaceModel& m) {
    Eigen::MatrixXd a(4, 4), b(4, 2), c(2, 4);
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) a(i, j) = m.theta[i * 4 + j];
      for (int j = 0; j < 2; ++j) b(i, j) = m.theta[m.offset_b() + i * 2 + j];
    }
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) c(i, j) = m.theta[m.offset_c() + i * 4 + j];
    }
    Eigen::MatrixXd g = c * (Eigen::MatrixXd::Identity(4, 4) - a).inverse() * b;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 2; ++j) g(i, j) *= m.y_scale[i] / m.u_scale[j];
    }
    return g;
  };
  const Eigen::MatrixXd g = gains(fit.model), g0 = gains(truth);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      INFO("gain " << i << "," << j);
      CHECK(g(i, j) == Approx(g0(i, j)).margin(0.01 * g0.cwiseAbs().maxCoeff()));
    }
    CHECK(fit.fit_percent[0][i] > 99.0);
  }
}

TEST_CASE("Nonlinear state-space fits refuse records and specs that do not fit together", "[identification][nlss]") {
  NonlinearStateSpaceSpec spec;
  spec.states = 3;
  MimoRecord two_outputs{{Excitation(500, 0.0)}, {Excitation(500, 1.0), Excitation(500, 2.0)}};
  CHECK_THROWS_WITH(FitNonlinearStateSpace(spec, {two_outputs}, NonlinearFitOptions{}),
                    Catch::Contains("states = 3, expected a positive multiple of the 2 outputs"));
  MimoRecord bad{{Excitation(500, 0.0)}, {Excitation(500, 1.0)}};
  bad.y[0][10] = NAN;
  spec.states = 2;
  CHECK_THROWS_WITH(FitNonlinearStateSpace(spec, {bad}, NonlinearFitOptions{}), Catch::Contains("sample 10: not finite"));
}

}  // namespace
}  // namespace derrick::identification
