// DESIGN.md §4: fixed-step RK4, sample-and-hold, logging, divergence detection.

#include <cmath>

#include <Eigen/Core>
#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/sim/rk4.h"
#include "derrick/sim/signal_log.h"
#include "derrick/sim/simulation_clock.h"
#include "derrick/sim/simulator.h"

namespace derrick::sim {
namespace {

// Damped oscillator ẍ + 2ζω ẋ + ω² x = 0 with a known closed-form solution.
struct Oscillator {
  using Scalar = double;
  using State = Eigen::Vector2d;
  using Input = double;  // an extra force, held
  double w = 3.0, zeta = 0.1;
  int num_states() const { return 2; }
  static std::string StateName(int i) { return i == 0 ? "x" : "v"; }
  void CalcDerivatives(const State& x, const Input& u, State& xd) const {
    xd << x[1], -2 * zeta * w * x[1] - w * w * x[0] + u;
  }
  double Exact(double t) const {  // x(0) = 1, v(0) = 0
    const double wd = w * std::sqrt(1 - zeta * zeta);
    return std::exp(-zeta * w * t) * (std::cos(wd * t) + zeta * w / wd * std::sin(wd * t));
  }
};

double ErrorAt(double dt) {
  Oscillator o;
  Rk4<Oscillator> rk4(2);
  Eigen::Vector2d x(1.0, 0.0);
  const int steps = static_cast<int>(std::lround(2.0 / dt));
  // The largest error over the run: the error at one instant oscillates with the solution and can
  // pass near zero, which would hide the order.
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    rk4.Step(o, 0.0, dt, x);
    worst = std::max(worst, std::abs(x[0] - o.Exact((k + 1) * dt)));
  }
  return worst;
}

TEST_CASE("RK4 is fourth order: halving dt divides the error by about 16", "[sim][rk4]") {
  const double e1 = ErrorAt(0.02), e2 = ErrorAt(0.01), e3 = ErrorAt(0.005);
  INFO("errors " << e1 << " " << e2 << " " << e3);
  // Ratios approach 2^4 = 16 as dt → 0; 15..17 covers the O(dt^5) remainder at these steps.
  CHECK(e1 / e2 == Approx(16.0).margin(1.0));
  CHECK(e2 / e3 == Approx(16.0).margin(1.0));
}

struct CountingLoop {
  int samples = 0, logs = 0, exo = 0;
  double held = 0;
  void Exogenous(int64_t, double, double&) { ++exo; }
  void Sample(int64_t, double t, const Eigen::Vector2d&, double& u) {
    ++samples;
    u = t;  // the held input is the sample time, so the ZOH is visible
    held = u;
  }
  void Log(int64_t, double, const Eigen::Vector2d&, const double&) { ++logs; }
};

TEST_CASE("controller samples and log rows follow the clock's multiples of dt", "[sim]") {
  const SimulationClock clock = MakeClock(1e-3, 1.0, 1e-2, 5e-2, "[simulation]");
  CHECK(clock.steps == 1000);
  CHECK(clock.control_every == 10);
  CHECK(clock.log_every == 50);
  Oscillator o;
  CountingLoop loop;
  Eigen::Vector2d x(1.0, 0.0);
  double u = 0;
  Simulate(o, clock, loop, x, u);
  CHECK(loop.samples == 100);
  CHECK(loop.logs == 21);  // t = 0, 0.05, …, 1.0
  CHECK(loop.exo == 1001);
  CHECK(loop.held == Approx(0.99));
}

TEST_CASE("bad clocks are InputErrors that name the key", "[sim][errors]") {
  CHECK_THROWS_WITH(MakeClock(0.0, 1.0, 1e-3, 1e-3, "[simulation]"), Catch::Contains("dt must be > 0"));
  CHECK_THROWS_WITH(MakeClock(-1e-5, 1.0, 1e-3, 1e-3, "[simulation]"), Catch::Contains("dt"));
  CHECK_THROWS_WITH(MakeClock(1e-3, 1.0, 1.5e-3, 1e-3, "[simulation]"),
                    Catch::Contains("sample_time") && Catch::Contains("not an integer multiple"));
  CHECK_THROWS_WITH(MakeClock(1e-3, 1.0, 1e-3, 1e-4, "[simulation]"), Catch::Contains("log_interval"));
  CHECK_THROWS_AS(MakeClock(1e-3, -1.0, 1e-3, 1e-3, "x"), InputError);
}

// An unstable plant ẋ = x·λ: diverges, and the error names the time and the state.
struct Unstable {
  using Scalar = double;
  using State = Eigen::Matrix<double, 1, 1>;
  using Input = double;
  int num_states() const { return 1; }
  static std::string StateName(int) { return "runaway"; }
  void CalcDerivatives(const State& x, const Input&, State& xd) const { xd[0] = 50.0 * x[0]; }
};
struct NoLoop {
  void Exogenous(int64_t, double, double&) {}
  void Sample(int64_t, double, const Unstable::State&, double&) {}
  void Log(int64_t, double, const Unstable::State&, const double&) {}
};

TEST_CASE("divergence stops the run and names the time and the signal", "[sim][errors]") {
  const SimulationClock clock = MakeClock(1e-2, 100.0, 1e-2, 1e-2, "x");
  Unstable plant;
  NoLoop loop;
  Unstable::State x;
  x[0] = 1.0;
  double u = 0;
  try {
    Simulate(plant, clock, loop, x, u, 1e6);
    FAIL("no divergence reported");
  } catch (const DivergenceError& e) {
    CHECK(e.signal() == "runaway");
    // e^(50 t) passes 1e6 at t = ln(1e6)/50 = 0.276 s; RK4 at dt = 0.01 lags a little.
    CHECK(e.time() == Approx(0.28).margin(0.02));
    CHECK(std::string(e.what()).find("runaway") != std::string::npos);
  }
}

TEST_CASE("the signal log is preallocated and refuses to grow", "[sim]") {
  SignalLog log;
  log.Reset({"a", "b"}, {"m", "s"}, 2);
  const double v[2] = {1, 2};
  log.Append(0.0, v);
  log.Append(1.0, v);
  CHECK_THROWS_AS(log.Append(2.0, v), std::length_error);
  CHECK(log.Column("b")[1] == 2);
  CHECK_THROWS_WITH(log.Column("c"), Catch::Contains("a, b"));
}

}  // namespace
}  // namespace derrick::sim
