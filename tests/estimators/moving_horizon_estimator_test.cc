// The moving-horizon estimator of [string state, rock stiffness] (moving_horizon_estimator.h) on
// strings simulated here with their own RK4 (the truth is that simulation): convergence to the
// simulated stiffness, the stiffness bounds, the window of one sample, and bad input.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "derrick/estimators/joint_bit_estimator.h"
#include "derrick/estimators/moving_horizon_estimator.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/input_error.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_string.h"

#include "support/field_string.h"

#include <catch2/catch.hpp>

namespace derrick::estimators {
namespace {

using testing::FieldString;

RockStiffnessParams Bit() {
  RockStiffnessParams bit;
  bit.bit_radius = 0.1;
  bit.xi = 0.7;
  return bit;
}

// The truth: the string with the drag bit (3.25) at stiffness `eps`, by classical RK4 written out
// here (not the estimators' code), with the surface measurements it gives.
struct SimulatedString {
  SimulatedString(const ObserverModel& m, const RockStiffnessParams& bit, double rop, double tm)
      : m(m), bit(bit), rop(rop), tm(tm), x(Eigen::VectorXd::Zero(m.num_states())) {
    for (int i = 1; i < m.num_states(); i += 2) x(i) = 5.0;  // spinning at about where Tm balances the losses
  }
  void Step(double dt, double eps) {
    const int ns = m.num_states();
    const auto f = [&](const Eigen::VectorXd& s) -> Eigen::VectorXd {
      Eigen::VectorXd d = m.a * s + m.b * tm;
      if (rop > 0.0) d -= m.e_bit * (std::numbers::pi * bit.bit_radius * bit.bit_radius * rop * eps / s(ns - 1));
      return d;
    };
    const Eigen::VectorXd k1 = f(x), k2 = f(x + 0.5 * dt * k1), k3 = f(x + 0.5 * dt * k2), k4 = f(x + dt * k3);
    x += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    wob = rop > 0.0 ? 2.0 * std::numbers::pi * bit.bit_radius * bit.xi * rop * eps / x(ns - 1) : 0.0;
  }
  double bit_speed() const { return x(x.size() - 1); }

  const ObserverModel& m;
  RockStiffnessParams bit;
  double rop, tm;
  Eigen::VectorXd x;
  double wob = 0.0;
};

// W trusted (1 N² against W ≈ 9 N) so that ε is well observed; ε may move fast.
const JointEstimatorNoise kInformativeWob{.stiffness_variance = 1e6, .wob_measurement = 1.0};

TEST_CASE("MHE: converges to the simulated rock stiffness and bit speed, from a wrong start", "[estimators][mhe]") {
  const ObserverModel m = FieldString(1);  // order 4
  const int ns = m.num_states();
  const RockStiffnessParams bit = Bit();
  SimulatedString truth(m, bit, 0.01, 1.0e4);
  const double eps = 1e4, dt = 1e-3;
  MovingHorizonEstimator mhe(m, bit, kInformativeWob, Eigen::VectorXd::Constant(ns, 3.0), 5e3, 1e8);
  const double first_error = std::abs(5e3 - eps);
  for (int k = 0; k < 3000; ++k) {
    truth.Step(dt, eps);
    mhe.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
    REQUIRE(mhe.window_samples() == std::min(k + 1, 10));
  }
  INFO("eps " << eps << " estimated " << mhe.rock_stiffness() << "; bit speed " << truth.bit_speed() << " estimated "
              << mhe.bit_speed() << "; last solve: " << mhe.last_solve().message);
  // The data are the estimator's own model without noise: the only floor is the solver's tolerance,
  // so after 3 s (hundreds of the filter's time constants) 1e-4 of the initial error is generous.
  CHECK(std::abs(mhe.rock_stiffness() - eps) < 1e-4 * first_error);
  CHECK(mhe.bit_speed() == Approx(truth.bit_speed()).epsilon(1e-5));
  CHECK(mhe.last_solve().converged);
  CHECK(mhe.unconverged_solves() == 0);
  const double tob = std::numbers::pi * bit.bit_radius * bit.bit_radius * truth.rop * eps / truth.bit_speed();  // (7.15)
  CHECK(mhe.TorqueOnBit(truth.wob, truth.rop) == Approx(tob).epsilon(1e-4));
}

TEST_CASE("MHE: ε walks within the window, so a long window follows a step in the rock as a short one does",
          "[estimators][mhe]") {
  // ε steps 1e4 → 1.5e4 Pa at 2 s with q_ε = 1e6 Pa²/s: over a 10-sample window its random walk
  // (σ = 100 Pa) is no longer negligible. Each estimator's ∫(ε̂ − ε)²dt over the 0.3 s after the step.
  const ObserverModel m = FieldString(1);
  const int ns = m.num_states();
  const RockStiffnessParams bit = Bit();
  const double dt = 1e-3;
  const auto step_ise = [&](auto& estimator) {
    SimulatedString truth(m, bit, 0.01, 1.0e4);
    double ise = 0.0;
    for (int k = 0; k < 2300; ++k) {
      const double eps = k < 2000 ? 1e4 : 1.5e4;
      truth.Step(dt, eps);
      estimator.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
      if (k >= 2000) ise += dt * std::pow(estimator.rock_stiffness() - eps, 2);
    }
    return ise;
  };
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(ns, 5.0);
  JointBitEstimator ekf(m, bit, kInformativeWob, start, 1e4, 1e6);
  MovingHorizonOptions one, ten;
  one.window = 1;
  ten.window = 10;
  MovingHorizonEstimator mhe1(m, bit, kInformativeWob, start, 1e4, 1e6, one);
  MovingHorizonEstimator mhe10(m, bit, kInformativeWob, start, 1e4, 1e6, ten);
  const double e_ekf = step_ise(ekf), e1 = step_ise(mhe1), e10 = step_ise(mhe10);
  INFO("ISE after the step: EKF " << e_ekf << ", MHE N = 1 " << e1 << ", N = 10 " << e10 << " Pa^2.s");
  // The step itself, held for the 0.3 s, would give 2.5e7·0.3 = 7.5e6: each one follows it.
  CHECK(e_ekf < 0.5 * 7.5e6);
  CHECK(e1 < 1.001 * e_ekf);
  // With ε held over the window (the formulation before the walk was in it) N = 10 lagged N = 1 by
  // 0.19 %; with the walk the two agree to 0.01 %.
  CHECK(e10 < 1.0005 * e1);
}

TEST_CASE("MHE: the rock stiffness never leaves its bounds, where the EKF's does", "[estimators][mhe]") {
  const ObserverModel m = FieldString(1);
  const int ns = m.num_states();
  const RockStiffnessParams bit = Bit();
  const double dt = 1e-3;
  SECTION("upper bound below the truth: the estimate stops on it") {
    SimulatedString truth(m, bit, 0.01, 1.0e4);
    MovingHorizonOptions o;
    o.max_rock_stiffness = 8e3;  // the truth is 1e4
    MovingHorizonEstimator mhe(m, bit, kInformativeWob, Eigen::VectorXd::Constant(ns, 5.0), 5e3, 1e8, o);
    double highest = 0.0;
    for (int k = 0; k < 1500; ++k) {
      truth.Step(dt, 1e4);
      mhe.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
      highest = std::max(highest, mhe.rock_stiffness());
    }
    CHECK(highest <= 8e3);
    CHECK(mhe.rock_stiffness() == 8e3);  // the data pull it up: it ends on the bound, exactly
  }
  SECTION("no rock and a noisy W: the estimate stays >= 0") {
    // ε = 0 and W measured with a deterministic ±2 N error: the least-squares ε of a window is often
    // negative, as the EKF's (unbounded) estimate shows.
    SimulatedString truth(m, bit, 0.01, 1.0e4);
    MovingHorizonEstimator mhe(m, bit, kInformativeWob, Eigen::VectorXd::Constant(ns, 5.0), 2e3, 1e8);
    JointBitEstimator ekf(m, bit, kInformativeWob, Eigen::VectorXd::Constant(ns, 5.0), 2e3, 1e8);
    double lowest_mhe = 1e300, lowest_ekf = 1e300;
    int on_bound = 0;
    for (int k = 0; k < 1500; ++k) {
      truth.Step(dt, 0.0);
      const double wob = truth.wob + 2.0 * std::sin(0.37 * k) * std::cos(0.011 * k);
      mhe.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), wob);
      ekf.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), wob);
      lowest_mhe = std::min(lowest_mhe, mhe.rock_stiffness());
      lowest_ekf = std::min(lowest_ekf, ekf.rock_stiffness());
      on_bound += mhe.rock_stiffness() == 0.0;
    }
    INFO("lowest eps: MHE " << lowest_mhe << ", EKF " << lowest_ekf << "; MHE on the bound " << on_bound << " times");
    REQUIRE(lowest_ekf < 0.0);  // the case does push ε below its bound
    CHECK(lowest_mhe >= 0.0);
    CHECK(on_bound > 0);
  }
}

TEST_CASE("MHE with a window of one sample: ε held while the bit does not cut, P(ε) grows by q·dt, ωb tracked",
          "[estimators][mhe]") {
  const ObserverModel m = FieldString(2);  // order 6
  const int ns = m.num_states();
  const RockStiffnessParams bit = Bit();
  SimulatedString truth(m, bit, 0.0, 1.0e4);  // v = 0: no cut, the model is linear and ε unobservable
  JointEstimatorNoise noise;
  MovingHorizonOptions o;
  o.window = 1;
  const double eps0 = 3e3, var0 = 1e4, dt = 1e-3;
  MovingHorizonEstimator mhe(m, bit, noise, Eigen::VectorXd::Constant(ns, 3.0), eps0, var0, o);
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    truth.Step(dt, 0.0);
    mhe.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
    REQUIRE(mhe.window_samples() == 1);
    REQUIRE(mhe.rock_stiffness() == eps0);  // nothing in the window depends on ε: its prior holds it exactly
  }
  // The arrival covariance has slid steps − 1 times, each adding q_ε·dt (ε is uncoupled from x
  // without a cut); round-off of the sum only.
  const double expected = var0 + noise.stiffness_variance * dt * (steps - 1);
  CHECK(mhe.arrival_covariance()(ns, ns) == Approx(expected).epsilon(1e-12));
  // Noise-free data of the estimator's own (linear) model: the error from the wrong start decays
  // (a filter that diverged or stopped updating would keep it); 1 % after 2 s.
  INFO("bit speed " << truth.bit_speed() << " estimated " << mhe.bit_speed() << ", started at 3 against 5");
  CHECK(std::abs(mhe.bit_speed() - truth.bit_speed()) < 0.01 * 2.0);
  // While the bit does not cut, T̂ is the torque the measured W implies, Rb·W/(2ξ).
  CHECK(mhe.TorqueOnBit(1.0, 0.0) == Approx(bit.bit_radius / (2.0 * bit.xi)));
}

TEST_CASE("MHE with the filtered arrival cost is the Kalman filter on a linear model, for any window",
          "[estimators][mhe]") {
  // With v = 0 the bit does not cut and the model is linear. The MHE's window then has the EKF's
  // discrete-time model (one RK4 substep a sample, the impulses' variance q_T·dt equal to the EKF's
  // Q·dt on the speeds), and a prior that is the EKF's estimate N samples back: the window's
  // least-squares solution is the Kalman filter's estimate (Rao and Rawlings' equivalence). The
  // angle noise is zero here because the window leaves it out (the header says why).
  const ObserverModel m = FieldString(2);  // order 6
  const int ns = m.num_states();
  const RockStiffnessParams bit = Bit();
  JointEstimatorNoise noise;
  noise.angle_variance = 0.0;
  const double dt = 1e-3;
  const int window = GENERATE(1, 10);
  MovingHorizonOptions o;
  o.window = window;
  // Solved to τ = 1e-10: within √n·τ < 1e-8 prior standard deviations (≤ 1) of the optimum.
  o.gradient_tolerance = 1e-10;
  SimulatedString truth(m, bit, 0.0, 1.0e4);
  MovingHorizonEstimator mhe(m, bit, noise, Eigen::VectorXd::Constant(ns, 3.0), 3e3, 1e4, o);
  JointBitEstimator ekf(m, bit, noise, Eigen::VectorXd::Constant(ns, 3.0), 3e3, 1e4);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    truth.Step(dt, 0.0);
    mhe.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
    ekf.Step(dt, truth.tm, truth.rop, truth.x(0), truth.x(1), truth.wob);
    const Eigen::VectorXd size = ekf.state().cwiseAbs().cwiseMax(1.0);
    worst = std::max(worst, ((mhe.state() - ekf.state()).cwiseAbs().array() / size.array()).maxCoeff());
  }
  INFO("window " << window << ": largest difference of [x, eps] relative to their size " << worst
                 << "; bit speed error of the EKF " << std::abs(ekf.bit_speed() - truth.bit_speed()));
  // The two compute one estimate by different arithmetic (a Joseph update with an explicit inverse
  // against a whitened QR solve over the window), each recursively over 1000 samples; the estimate
  // errors are ~1e-3 of the states' size, so a different method would differ by far more than 1e-6.
  CHECK(worst < 1e-6);
}

TEST_CASE("MHE: a window whose cost overflows is a divergence, reported as NaN, not an exception", "[estimators][mhe]") {
  const ObserverModel m = FieldString(1);
  MovingHorizonEstimator mhe(m, Bit(), JointEstimatorNoise{}, Eigen::VectorXd::Zero(m.num_states()), 0.0, 1e4);
  mhe.Step(1e-3, 1e4, 0.01, 0.0, 5.0, 1.0);
  REQUIRE(std::isfinite(mhe.bit_speed()));
  // φr = 1e300 rad is finite, but its residual squared (1e606 over 1e-6 rad²) is not.
  CHECK_NOTHROW(mhe.Step(1e-3, 1e4, 0.01, 1e300, 5.0, 1.0));
  CHECK(std::isnan(mhe.bit_speed()));
  CHECK(mhe.last_solve().message.find("diverged") != std::string::npos);
  mhe.Step(1e-3, 1e4, 0.01, 0.0, 5.0, 1.0);  // and it stays diverged
  CHECK(std::isnan(mhe.rock_stiffness()));
}

TEST_CASE("MHE: bad parameters and inputs are InputErrors that name them", "[estimators][mhe]") {
  const ObserverModel m = FieldString(1);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(m.num_states());
  const RockStiffnessParams bit = Bit();
  const JointEstimatorNoise noise;
  const auto make = [&](const JointEstimatorNoise& n, const Eigen::VectorXd& x, double eps, double var,
                        const MovingHorizonOptions& o) { return MovingHorizonEstimator(m, bit, n, x, eps, var, o); };
  MovingHorizonOptions o;
  CHECK_NOTHROW(make(noise, x0, 0.0, 1e4, o));
  MovingHorizonOptions zero_window = o;
  zero_window.window = 0;
  CHECK_THROWS_WITH(make(noise, x0, 0.0, 1e4, zero_window), Catch::Contains("window"));
  MovingHorizonOptions bad_bound = o;
  bad_bound.max_rock_stiffness = -1.0;
  CHECK_THROWS_WITH(make(noise, x0, 0.0, 1e4, bad_bound), Catch::Contains("max_rock_stiffness"));
  CHECK_THROWS_WITH(make(noise, Eigen::VectorXd::Zero(3), 0.0, 1e4, o), Catch::Contains("initial state"));
  Eigen::VectorXd nan = x0;
  nan(1) = std::nan("");
  CHECK_THROWS_WITH(make(noise, nan, 0.0, 1e4, o), Catch::Contains("initial state"));
  CHECK_THROWS_WITH(make(noise, x0, -1.0, 1e4, o), Catch::Contains("initial rock stiffness"));
  CHECK_THROWS_WITH(make(noise, x0, 2e10, 1e4, o), Catch::Contains("initial rock stiffness"));
  CHECK_THROWS_WITH(make(noise, x0, 0.0, 0.0, o), Catch::Contains("stiffness variance"));
  JointEstimatorNoise bad_noise = noise;
  bad_noise.wob_measurement = 0.0;
  CHECK_THROWS_AS(make(bad_noise, x0, 0.0, 1e4, o), InputError);
  bad_noise = noise;
  bad_noise.torque_variance = -1.0;
  CHECK_THROWS_WITH(make(bad_noise, x0, 0.0, 1e4, o), Catch::Contains("torque variance"));
  RockStiffnessParams bad_bit = bit;
  bad_bit.bit_radius = 0.0;
  CHECK_THROWS_AS(MovingHorizonEstimator(m, bad_bit, noise, x0, 0.0, 1e4, o), InputError);

  MovingHorizonEstimator mhe = make(noise, x0, 0.0, 1e4, o);
  CHECK_THROWS_WITH(mhe.Step(0.0, 1e4, 0.01, 0.0, 5.0, 1.0), Catch::Contains("dt"));
  CHECK_THROWS_WITH(mhe.Step(1e-3, 1e4, 0.01, 0.0, std::nan(""), 1.0), Catch::Contains("top-drive speed"));
  CHECK_THROWS_WITH(mhe.Step(1e-3, 1e4, 0.01, 0.0, 5.0, INFINITY), Catch::Contains("weight on bit"));
  CHECK(mhe.window_samples() == 0);  // a refused sample leaves the window as it was
}

}  // namespace
}  // namespace derrick::estimators
