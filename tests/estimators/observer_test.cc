// Bit-speed observers (7.4)–(7.10) and their syntheses on the n-element string of lib/model, and the
// rock-stiffness / torque-on-bit estimator (7.13)–(7.15). Reference values are analytic: requested
// poles, the trace identity of binomial gains, the Riccati residual, exact convergence of a linear
// observer on its own model, and the closed-form relaxation of (7.13).

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>
#include <ceres/jet.h>

#include "derrick/control/eso_gains.h"
#include "derrick/estimators/joint_bit_estimator.h"
#include "derrick/estimators/luenberger_observer.h"
#include "derrick/estimators/observer_gains.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/estimators/rock_stiffness_estimator.h"
#include "derrick/input_error.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_string.h"

#include "support/field_string.h"

#include <catch2/catch.hpp>

namespace derrick::estimators {
namespace {

using testing::FieldString;

// The distance from `wanted` to the nearest eigenvalue in `actual`.
double Nearest(const Eigen::VectorXcd& actual, std::complex<double> wanted) {
  double best = 1e300;
  for (Eigen::Index i = 0; i < actual.size(); ++i) best = std::min(best, std::abs(actual(i) - wanted));
  return best;
}

TEST_CASE("ESO binomial gains (5.16) put the poles of an integrator chain at -w0, orders 2..10", "[estimators][eso]") {
  // w0 = 1: β_i = C(n, i)·w0^i makes the polynomial of any w0 this one with s → s/w0, exactly; a
  // companion matrix with w0 = 20 at n = 10 has entries up to 1e13, and the eigenvalue solver (not
  // the gains) then loses the poles (errors of 240 rad/s measured, with the trace still right).
  for (const double w0 : {1.0}) {
    for (int n = 2; n <= control::kMaxEsoOrder; ++n) {
      const Eigen::VectorXd beta = control::BinomialEsoGains(n, w0);
      // ESO error dynamics: a chain of n integrators observed at its first state, A − L·C companion.
      Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
      for (int i = 0; i + 1 < n; ++i) a(i, i + 1) = 1.0;
      for (int i = 0; i < n; ++i) a(i, 0) -= beta(i);
      const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues();
      // The trace is exact (−n·w0). A pole of multiplicity n moves under a perturbation δ of the
      // matrix by ~(δ·w0^(n−1))^(1/n): with backward error δ ≈ 1e-15·‖A‖, the bound below.
      CHECK(ev.sum().real() == Approx(-n * w0).epsilon(1e-9));
      const double tol = 4.0 * std::pow(1e-15 * a.norm() * std::pow(w0, n - 1), 1.0 / n);
      for (Eigen::Index i = 0; i < ev.size(); ++i) CHECK(std::abs(ev(i) + w0) < tol);
    }
  }
}

TEST_CASE("Pole placement puts the string observer's poles where requested, orders 4..10", "[estimators][placement]") {
  for (int elements = 1; elements <= 4; ++elements) {
    const ObserverModel m = FieldString(elements);
    const int ns = m.num_states();
    // The string's modes shifted 3/s to the left, and a set with the slowest pair replaced.
    const Eigen::VectorXcd shifted = ShiftedPoles(m, 3.0);
    Eigen::VectorXcd moved = shifted;
    for (Eigen::Index i = 0; i < moved.size(); ++i) {
      if (std::abs(moved(i).imag()) < 1e-9) moved(i) *= 1.5;  // real ones 50 % faster
    }
    for (const Eigen::VectorXcd& wanted : {shifted, moved}) {
      const PolePlacement placed = PlaceObserverPoles(m, wanted);
      const ObserverAnalysis a = AnalyseObserver(m, placed.gain);
      INFO("order " << ns << ", condition of X " << placed.condition);
      CHECK(a.stable);
      for (Eigen::Index i = 0; i < wanted.size(); ++i) CHECK(Nearest(a.eigenvalues, wanted(i)) < 1e-6 * std::abs(wanted(i)));
    }
  }
}

TEST_CASE("CheckPolesPlaced passes a placement that met its targets and refuses one round-off left behind",
          "[estimators][placement]") {
  const ObserverModel m = FieldString(2);
  const Eigen::VectorXcd wanted = ShiftedPoles(m, 3.0);
  const PolePlacement placed = PlaceObserverPoles(m, wanted);
  CHECK_NOTHROW(CheckPolesPlaced(wanted, AnalyseObserver(m, placed.gain), placed.condition));
  // One eigenvalue near two targets meets only one of them: the other is reported.
  ObserverAnalysis twice;
  twice.eigenvalues = Eigen::VectorXcd::Constant(2, std::complex<double>(-5.0, 0.0));
  Eigen::VectorXcd two(2);
  two << std::complex<double>(-5.0, 0.0), std::complex<double>(-7.0, 0.0);
  CHECK_THROWS_WITH(CheckPolesPlaced(two, twice, 1.0), Catch::Contains("the pole -7+0i was missed by"));
  // Targets 1e4/s to the left of a string whose modes are at a few rad/s: X is singular to
  // round-off and the placement leaves a pole behind; refused, not reported as placed.
  const Eigen::VectorXcd far = ShiftedPoles(m, 1e4);
  const PolePlacement failed = PlaceObserverPoles(m, far);
  CHECK_THROWS_AS(CheckPolesPlaced(far, AnalyseObserver(m, failed.gain), failed.condition), InputError);
}

TEST_CASE("The thesis's parameterisation (7.10): coefficients as printed, and where its poles really are",
          "[estimators][thesis]") {
  const Eigen::MatrixXd l4 = ThesisBinomialGain(4, 2.3, 1.0);
  // (7.5): [4ω1 6ω1² 4ω1³ ω1⁴] and the same in ω2.
  CHECK(l4(0, 0) == Approx(4 * 2.3));
  CHECK(l4(1, 0) == Approx(6 * 2.3 * 2.3));
  CHECK(l4(2, 0) == Approx(4 * std::pow(2.3, 3)));
  CHECK(l4(3, 0) == Approx(std::pow(2.3, 4)));
  CHECK(l4(3, 1) == Approx(1.0));
  for (int elements = 1; elements <= 3; ++elements) {
    const ObserverModel m = FieldString(elements);
    const ObserverAnalysis a = AnalyseObserver(m, ThesisBinomialGain(m.num_states(), 2.3, 1.0));
    INFO("order " << m.num_states() << ": max real part " << a.max_real_part << ", fastest |λ| " << a.max_magnitude);
    // None of them is at −2.3 or −1: the string is not an integrator chain.
    CHECK(Nearest(a.eigenvalues, -2.3) > 0.01);
    CHECK(Nearest(a.eigenvalues, -1.0) > 0.01);
    CHECK(a.eigenvalues.size() == m.num_states());
  }
  CHECK_THROWS_AS(ThesisBinomialGain(5, 2.3, 1.0), InputError);
  CHECK_THROWS_AS(ThesisBinomialGain(4, 0.0, 1.0), InputError);
}

TEST_CASE("The steady-state Kalman gain satisfies its Riccati equation and gives a stable observer",
          "[estimators][kalman]") {
  for (int elements : {1, 3, 10}) {
    const ObserverModel m = FieldString(elements);
    const Eigen::MatrixXd q = TorqueProcessNoise(m, 1e6, 1e-8);
    const Eigen::Matrix2d r = Eigen::Vector2d(1e-6, 1e-4).asDiagonal();
    const KalmanGain k = SteadyStateKalmanGain(m, q, r);
    INFO("order " << m.num_states() << ": residual " << k.residual << " after " << k.iterations << " iterations");
    CHECK(k.residual < 1e-8);
    CHECK(k.covariance.isApprox(k.covariance.transpose(), 1e-12));
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.covariance).eigenvalues().minCoeff() > -1e-9 * k.covariance.norm());
    CHECK(AnalyseObserver(m, k.gain).stable);
  }
  const ObserverModel m = FieldString(1);
  CHECK_THROWS_AS(SteadyStateKalmanGain(m, Eigen::MatrixXd::Identity(3, 3), Eigen::Matrix2d::Identity()), InputError);
  CHECK_THROWS_AS(SteadyStateKalmanGain(m, Eigen::MatrixXd::Identity(4, 4), Eigen::Matrix2d::Zero()), InputError);
}

// The linear string driven by a torque, integrated by RK4 (the observer's own model: no model error).
struct LinearPlant {
  const ObserverModel& m;
  Eigen::VectorXd x;
  void Step(double dt, double tm) {
    const auto f = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return m.a * s + m.b * tm; };
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
};

// The observer sees y held over each step (a sampled measurement), so it converges to within
// O(dt) of the plant, not to zero: the tests check that residual falls with the step.
double RunFromWrongStart(const ObserverModel& m, const Eigen::MatrixXd& l, double duration, double dt,
                         double* initial_error) {
  LinearPlant plant{m, Eigen::VectorXd::Zero(m.num_states())};
  for (int i = 1; i < m.num_states(); i += 2) plant.x(i) = 6.0;  // spinning
  LuenbergerObserver obs(m, l, Eigen::VectorXd::Zero(m.num_states()));
  *initial_error = std::abs(plant.x(m.bit_speed_index()) - obs.bit_speed());
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) {
    const double tm = 2e4 * (1.0 + std::sin(0.7 * k * dt));
    obs.Step(dt, tm, plant.x(0), plant.x(1));
    plant.Step(dt, tm);
  }
  return std::abs(plant.x(m.bit_speed_index()) - obs.bit_speed());
}

TEST_CASE("With the true model and no noise the bit-speed estimate converges from a wrong state", "[estimators][observer]") {
  const ObserverModel m = FieldString(3);
  const Eigen::MatrixXd placed = PlaceObserverPoles(m, ShiftedPoles(m, 2.0)).gain;
  const KalmanGain kalman =
      SteadyStateKalmanGain(m, TorqueProcessNoise(m, 1e6, 1e-8), Eigen::Matrix2d(Eigen::Vector2d(1e-6, 1e-4).asDiagonal()));
  for (const Eigen::MatrixXd& l : {placed, kalman.gain}) {
    double e0 = 0.0;
    const double coarse = RunFromWrongStart(m, l, 20.0, 1e-3, &e0);
    const double fine = RunFromWrongStart(m, l, 20.0, 1e-4, &e0);
    INFO("bit-speed error: initial " << e0 << " rad/s; after 20 s " << coarse << " (dt = 1e-3 s), " << fine
                                     << " (dt = 1e-4 s); slowest pole " << AnalyseObserver(m, l).max_real_part);
    CHECK(fine < 0.2 * coarse);  // the residual is the O(dt) hold error
    CHECK(fine < 1e-3 * e0);
  }
}

TEST_CASE("An observer of order 200 builds and runs stably", "[estimators][order200]") {
  const ObserverModel m = FieldString(99);
  REQUIRE(m.num_states() == 200);
  const PolePlacement placed = PlaceObserverPoles(m, ShiftedPoles(m, 2.0));
  const ObserverAnalysis a = AnalyseObserver(m, placed.gain);
  INFO("order 200 pole placement: condition " << placed.condition << ", max real part " << a.max_real_part);
  const KalmanGain k =
      SteadyStateKalmanGain(m, TorqueProcessNoise(m, 1e6, 1e-8), Eigen::Matrix2d(Eigen::Vector2d(1e-6, 1e-4).asDiagonal()));
  INFO("Kalman: residual " << k.residual << ", iterations " << k.iterations);
  CHECK(k.residual < 1e-6);
  const ObserverAnalysis ka = AnalyseObserver(m, k.gain);
  CHECK(ka.stable);
  double e0 = 0.0;
  const double e = RunFromWrongStart(m, k.gain, 5.0, std::min(1e-3, 1.0 / ka.max_magnitude), &e0);
  INFO("order-200 Kalman observer: bit-speed error " << e0 << " -> " << e);
  CHECK(std::isfinite(e));
  CHECK(e < e0);
}

TEST_CASE("One observer step is classical RK4 on the dense error dynamics, to round-off", "[estimators][observer]") {
  // The reference is written out independently of sim::Rk4 and of the sparse products: the dense
  // x̂' = (A − L·C)·x̂ + B·Tm + L·y of ObserverMatrix, with the textbook RK4 weights.
  const ObserverModel m = FieldString(3);
  const Eigen::MatrixXd l = PlaceObserverPoles(m, ShiftedPoles(m, 2.0)).gain;
  const Eigen::MatrixXd alc = ObserverMatrix(m, l);
  Eigen::VectorXd x0(m.num_states());
  for (int i = 0; i < x0.size(); ++i) x0(i) = 0.3 * i - 1.0;
  const double dt = 1e-3, tm = 1.5e4, phi = 0.2, omega = 6.0;
  const Eigen::Vector2d y(phi, omega);
  const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return alc * x + m.b * tm + l * y; };
  const Eigen::VectorXd k1 = f(x0), k2 = f(x0 + 0.5 * dt * k1), k3 = f(x0 + 0.5 * dt * k2), k4 = f(x0 + dt * k3);
  const Eigen::VectorXd expected = x0 + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);

  LuenbergerObserver obs(m, l, x0);
  obs.Step(dt, tm, phi, omega);
  // The two differ in the order of additions only: a few ulps of the state and of the increment.
  const double scale = x0.cwiseAbs().maxCoeff() + (expected - x0).cwiseAbs().maxCoeff();
  INFO("largest difference " << (obs.state() - expected).cwiseAbs().maxCoeff() << ", scale " << scale);
  CHECK((obs.state() - expected).cwiseAbs().maxCoeff() < 1e-14 * scale);
}

TEST_CASE("The estimators keep their own copy of the model", "[estimators][observer][ekf]") {
  const ObserverModel m = FieldString(2);
  const Eigen::MatrixXd l = PlaceObserverPoles(m, ShiftedPoles(m, 2.0)).gain;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(m.num_states(), 1.0);
  RockStiffnessParams bit;
  ObserverModel scratch = m;
  LuenbergerObserver kept(scratch, l, x0);
  JointBitEstimator ekf_kept(scratch, bit, JointEstimatorNoise{}, x0, 1e4, 1e8);
  scratch = ObserverModel{};  // the caller's model is gone: a held pointer would now read garbage
  LuenbergerObserver fresh(m, l, x0);
  JointBitEstimator ekf_fresh(m, bit, JointEstimatorNoise{}, x0, 1e4, 1e8);
  for (int k = 0; k < 100; ++k) {
    kept.Step(1e-3, 1e4, 0.0, 5.0);
    fresh.Step(1e-3, 1e4, 0.0, 5.0);
    ekf_kept.Step(1e-3, 1e4, 0.01, 0.0, 5.0, 1e5);
    ekf_fresh.Step(1e-3, 1e4, 0.01, 0.0, 5.0, 1e5);
  }
  CHECK(kept.state() == fresh.state());
  CHECK(ekf_kept.state() == ekf_fresh.state());
}

TEST_CASE("The observer in ceres::Jet: its derivative with respect to a gain is the finite difference's",
          "[estimators][observer][jet]") {
  using Jet = ceres::Jet<double, 1>;
  const ObserverModel m = FieldString(1);  // order 4
  const Eigen::MatrixXd l = PlaceObserverPoles(m, ShiftedPoles(m, 2.0)).gain;
  const int ns = m.num_states();
  const int row = ns - 1;  // the bit-speed row of the ωr column: the gain that moves ω̂b most directly
  const auto run = [&](const auto& observer_gain, auto x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    BasicLuenbergerObserver<T> obs(m, observer_gain, x);
    for (int k = 0; k < 2000; ++k) {
      const double t = 1e-3 * k;
      obs.Step(1e-3, T(2e4 * (1.0 + std::sin(0.7 * t))), T(0.1 * t), T(6.0 + std::sin(3.0 * t)));
    }
    return obs.bit_speed();
  };
  Eigen::Matrix<Jet, Eigen::Dynamic, Eigen::Dynamic> lj = l.cast<Jet>();
  lj(row, 1).v[0] = 1.0;
  const Jet wb = run(lj, Eigen::Matrix<Jet, Eigen::Dynamic, 1>::Zero(ns).eval());

  const double h = 1e-6 * std::abs(l(row, 1));
  Eigen::MatrixXd up = l, down = l;
  up(row, 1) += h;
  down(row, 1) -= h;
  const double plain = run(l, Eigen::VectorXd::Zero(ns).eval());
  const double slope = (run(up, Eigen::VectorXd::Zero(ns).eval()) - run(down, Eigen::VectorXd::Zero(ns).eval())) / (2 * h);
  INFO("d(bit speed)/dL = " << wb.v[0] << " (Jet), " << slope << " (central difference, h = " << h << ")");
  CHECK(wb.a == Approx(plain).epsilon(1e-14));  // the value part is the double observer's arithmetic
  // The central difference's truncation is O(h²) and its round-off ~1e-16·|ω̂b|/h: both far below 1e-6.
  CHECK(wb.v[0] == Approx(slope).epsilon(1e-6));
  CHECK(wb.v[0] != 0.0);
}

TEST_CASE("Rock stiffness (7.13) converges after a step of eps, and (7.15) gives the torque on bit", "[estimators][rock]") {
  RockStiffnessParams p;
  p.gamma = 5e7;
  p.bit_radius = 0.1;
  p.xi = 0.7;
  const double v = 0.01, wb = 2.0;  // m/s, rad/s
  const double d = 2.0 * std::numbers::pi * v / wb, h = 0.5 * p.bit_radius * p.bit_radius * d;
  RockStiffnessEstimator est(p, 1e8);
  double eps = 1e8;
  const double dt = 0.01;
  for (int k = 0; k < 20000; ++k) {
    if (k == 5000) eps = 2e8;  // the step of ε
    const double wob = p.bit_radius * p.xi * eps * d;  // (3.25) Wc
    est.Step(dt, wob, v, wb);
  }
  // The error decays as exp(−γ·h²·t): after 150 s of the new ε it is at most e^(−γh²·150) of the step.
  const double remaining = std::exp(-p.gamma * h * h * 150.0);
  INFO("rate γh² = " << p.gamma * h * h << " 1/s");
  CHECK(std::abs(est.rock_stiffness() - 2e8) <= 1e8 * remaining * 1.001 + 1e-3);
  const double wob = p.bit_radius * p.xi * 2e8 * d;
  CHECK(est.TorqueOnBit(wob, v, wb) == Approx(0.5 * p.bit_radius * p.bit_radius * 2e8 * d).epsilon(1e-6));
  // Sticking bit: ε̂ is held.
  const double held = est.rock_stiffness();
  est.Step(1.0, 0.0, v, 0.0);
  CHECK(est.rock_stiffness() == held);
  CHECK_THROWS_AS(RockStiffnessEstimator(RockStiffnessParams{0.0, 0.1, 1.0, 0.1}, 1e8), InputError);
}

}  // namespace
}  // namespace derrick::estimators

namespace derrick::estimators {
namespace {

TEST_CASE("The joint EKF tracks bit speed and a step of rock stiffness on its own model", "[estimators][ekf]") {
  const ObserverModel m = FieldString(2);  // order 6
  const int ns = m.num_states();
  RockStiffnessParams bit;
  bit.bit_radius = 0.1;
  bit.xi = 0.7;
  const double v = 0.01, tm = 1.0e4;  // m/s, N·m
  // The truth: the same augmented model, ε stepping 1e4 → 2e4 Pa at 10 s; the string spins at
  // ~the speed where Tm balances the viscous and bit torques.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(ns);
  for (int i = 1; i < ns; i += 2) x(i) = 5.0;
  double eps = 1e4;
  const auto f = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd {
    return m.a * s + m.b * tm - m.e_bit * (std::numbers::pi * bit.bit_radius * bit.bit_radius * v * eps / s(ns - 1));
  };
  JointEstimatorNoise noise;
  noise.stiffness_variance = 1e6;
  noise.wob_measurement = 1.0;
  JointBitEstimator ekf(m, bit, noise, Eigen::VectorXd::Constant(ns, 3.0), 5e3, 1e8);
  const double dt = 1e-3;
  double first_error = -1.0;
  for (int k = 0; k < 20000; ++k) {
    if (k == 10000) eps = 2e4;
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double wob = 2.0 * std::numbers::pi * bit.bit_radius * bit.xi * v * eps / x(ns - 1);
    ekf.Step(dt, tm, v, x(0), x(1), wob);
    if (k == 0) first_error = std::abs(ekf.bit_speed() - x(ns - 1));
  }
  INFO("bit speed " << x(ns - 1) << " estimated " << ekf.bit_speed() << "; eps 2e4 estimated " << ekf.rock_stiffness()
                    << "; first bit-speed error " << first_error);
  CHECK(ekf.rock_stiffness() == Approx(2e4).epsilon(1e-3));
  CHECK(ekf.bit_speed() == Approx(x(ns - 1)).epsilon(1e-4));
  const double wob = 2.0 * std::numbers::pi * bit.bit_radius * bit.xi * v * eps / x(ns - 1);
  CHECK(ekf.TorqueOnBit(wob, v) == Approx(std::numbers::pi * 0.01 * v * 2e4 / x(ns - 1)).epsilon(2e-3));
}

}  // namespace
}  // namespace derrick::estimators
