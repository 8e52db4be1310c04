#include "derrick/sim/rk4_stability.h"

#include <cmath>
#include <complex>

#include <Eigen/Core>
#include <Eigen/LU>
#include <catch2/catch.hpp>

#include "derrick/model/actuator.h"
#include "derrick/sim/rk4.h"

namespace derrick::sim {
namespace {

using Catch::Matchers::WithinRel;

// The actuator (3.1) alone, as the plants integrate it: x = [τ, τ̇], the command held at 0.
struct ActuatorAlone {
  using State = Eigen::Vector2d;
  using Input = double;
  model::Actuator<double> actuator;
  int num_states() const { return 2; }
  void CalcDerivatives(const State& x, const Input& u, State& xdot) const {
    actuator.CalcDerivatives(x[0], x[1], u, xdot.data());
  }
};

// |τ| after `steps` RK4 steps of dt from τ = 1 N·m at rest, or the first |τ| above 1e6.
double TorqueAfter(double wn, double zeta, double dt, int steps) {
  ActuatorAlone plant{model::Actuator<double>({wn, zeta, 1e300})};
  Rk4<ActuatorAlone> rk4(2);
  Eigen::Vector2d x(1.0, 0.0);
  for (int k = 0; k < steps && std::abs(x[0]) <= 1e6; ++k) rk4.Step(plant, 0.0, dt, x);
  return std::abs(x[0]);
}

TEST_CASE("RK4 stability: the real-axis limit, scaled to any pole size", "[rk4]") {
  // The root of R(−x) = −1 other than none: 1 − x + x²/2 − x³/6 + x⁴/24 = −1 has the real root
  // x = 2.785293563405… (the RK4 real stability interval [−2.7853, 0] of every textbook).
  CHECK_THAT(Rk4LargestStableStep(-1.0, 10.0), WithinRel(2.785293563405, 1e-9));
  CHECK(Rk4Amplification(-2.785293563405) == Approx(1.0).margin(1e-9));
  CHECK_THAT(Rk4LargestStableStep(-1e300, 1.0), WithinRel(2.785293563405e-300, 1e-9));
  CHECK_THAT(Rk4LargestStableStep(-1e-3, 1e6), WithinRel(2785.293563405, 1e-9));
  // Near the imaginary axis the limit approaches 2√2 (|R(iy)|² = 1 − y⁶/72 + y⁸/576).
  CHECK_THAT(Rk4LargestStableStep(std::polar(1.0, M_PI / 2 + 1e-6), 10.0), WithinRel(2.0 * std::sqrt(2.0), 1e-4));
  // Within h_max, at the origin and in the right half-plane.
  CHECK(Rk4LargestStableStep(-1.0, 0.5) == 0.5);
  CHECK(Rk4LargestStableStep(0.0, 0.5) == 0.5);
  CHECK(Rk4LargestStableStep(1.0, 0.5) == 0.0);
}

TEST_CASE("RK4 stability: the actuator (3.1) decays just below the largest step and grows just above it", "[rk4]") {
  for (const double zeta : {0.05, 0.7, 1.0, 3.0}) {
    CAPTURE(zeta);
    const double wn = 1e4;
    const std::complex<double> fast =
        zeta >= 1.0 ? std::complex<double>(-wn * (zeta + std::sqrt(zeta * zeta - 1.0)), 0.0)
                    : wn * std::complex<double>(-zeta, -std::sqrt(1.0 - zeta * zeta));
    const double h = std::min(Rk4LargestStableStep(fast, 1.0), Rk4LargestStableStep(wn * wn / fast, 1.0));
    CHECK(TorqueAfter(wn, zeta, 0.98 * h, 20000) < 1.0);
    CHECK(TorqueAfter(wn, zeta, 1.02 * h, 20000) > 1e3);
  }
}

}  // namespace
}  // namespace derrick::sim

namespace derrick::sim {
namespace {

TEST_CASE("RK4 stability of a linearisation: its fastest decaying eigenvalue limits the step", "[rk4]") {
  // Eigenvalues −1e6, −1 and a growing +5 (the growing mode limits nothing), in a non-diagonal
  // basis so the solver must find them: J = V·diag·V⁻¹.
  Eigen::Matrix3d v;
  v << 1, 2, 0, 0, 1, 3, 1, 0, 1;
  const Eigen::Matrix3d jacobian = v * Eigen::Vector3d(-1e6, -1.0, 5.0).asDiagonal() * v.inverse();
  const Rk4ModeLimit limit = Rk4LimitOfJacobian(jacobian, 1.0);
  CHECK_THAT(limit.mode.real(), WithinRel(-1e6, 1e-9));
  CHECK_THAT(limit.largest_step, WithinRel(2.785293563405e-6, 1e-6));
  // Nothing decays fast enough to limit a step of 1e-7 s: h_max itself.
  CHECK(Rk4LimitOfJacobian(jacobian, 1e-7).largest_step == 1e-7);
  // An undamped oscillation at ω (λ = ±iω), exactly or with a real part of round-off's size:
  // RK4 keeps it up to ω·h = 2√2, and a real part of either sign that small changes nothing.
  for (const double real : {0.0, -1e-12 * 1e4, 1e-12 * 1e4}) {
    Eigen::Matrix2d oscillator;
    oscillator << real, 1e4, -1e4, real;
    CAPTURE(real);
    CHECK_THAT(Rk4LimitOfJacobian(oscillator, 1.0).largest_step, WithinRel(2.0 * std::sqrt(2.0) / 1e4, 1e-9));
  }
  // The central-difference Jacobian of a linear plant is its matrix, up to the round-off of the
  // quotient: |ẋ|·ε/step ≈ 3e4 · 2.2e-16 / 2e-6 ≈ 3e-6 (the steps are 1e-6·max(1, |x|)).
  ActuatorAlone plant{model::Actuator<double>({100.0, 0.5, 1e300})};
  const Eigen::MatrixXd j = NumericJacobian(plant, Eigen::Vector2d(3.0, -2.0), 0.0);
  CHECK(j(0, 0) == Approx(0.0).margin(1e-5));
  CHECK(j(0, 1) == Approx(1.0).margin(1e-5));
  CHECK(j(1, 0) == Approx(-1e4).margin(1e-5));
  CHECK(j(1, 1) == Approx(-100.0).margin(1e-5));
}

}  // namespace
}  // namespace derrick::sim
