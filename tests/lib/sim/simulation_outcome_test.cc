// sim::TrySimulate reports a divergence as an outcome (issue 14, item 3): the time and the state,
// from a state that leaves its bound or from a loop that declares the run out of bounds, without
// an exception leaving the simulation; sim::Simulate throws it as a DivergenceError for jobs.

#include <cmath>
#include <string>

#include <Eigen/Core>
#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/sim/simulator.h"

namespace derrick::sim {
namespace {

// ẋ = a·x: x(t) = x0·e^(a·t), so the time at which |x| crosses a bound is known analytically.
struct Growth {
  using Scalar = double;
  using State = Eigen::Matrix<double, 1, 1>;
  struct Input {};
  double a = 1.0;
  int num_states() const { return 1; }
  static std::string StateName(int) { return "x"; }
  void CalcDerivatives(const State& x, const Input&, State& xdot) const { xdot[0] = a * x[0]; }
};

struct Quiet {
  void Exogenous(int64_t, double, Growth::Input&) {}
  void Sample(int64_t, double, const Growth::State&, Growth::Input&) {}
  void Log(int64_t, double, const Growth::State&, const Growth::Input&) {}
};

// A loop that declares the run out of bounds at t ≥ 0.25 s, as tuning's envelope check does.
struct Envelope : Quiet {
  void Sample(int64_t, double t, const Growth::State&, Growth::Input&) {
    if (t >= 0.25) throw DivergenceError("out of the envelope", t, "speed");
  }
};

TEST_CASE("TrySimulate: a state above its bound is an outcome with the time and the state", "[sim][outcome]") {
  const Growth plant;
  Growth::State x;
  x[0] = 1.0;
  Growth::Input u;
  Quiet loop;
  // |x| crosses 100 at t = ln(100) = 4.605 s; RK4 at dt = 1e-3 lands within a step of it.
  const SimulationOutcome out = TrySimulate(plant, MakeClock(1e-3, 10.0, 1e-3, 1e-3, "test"), loop, x, u, 100.0);
  REQUIRE(out.diverged);
  CHECK_FALSE(static_cast<bool>(out));
  CHECK(out.state == "x");
  CHECK(out.time == Approx(std::log(100.0)).margin(1.5e-3));
  CHECK(out.message.find("state 'x'") != std::string::npos);
  // The same run through Simulate throws it.
  x[0] = 1.0;
  CHECK_THROWS_AS(Simulate(plant, MakeClock(1e-3, 10.0, 1e-3, 1e-3, "test"), loop, x, u, 100.0), DivergenceError);
}

TEST_CASE("TrySimulate: a loop's DivergenceError is an outcome, a finished run is not", "[sim][outcome]") {
  const Growth plant{-1.0};
  Growth::State x;
  x[0] = 1.0;
  Growth::Input u;
  Envelope envelope;
  const SimulationOutcome out = TrySimulate(plant, MakeClock(1e-3, 1.0, 0.05, 1e-3, "test"), envelope, x, u);
  REQUIRE(out.diverged);
  CHECK(out.state == "speed");
  CHECK(out.time == Approx(0.25));
  Quiet quiet;
  x[0] = 1.0;
  const SimulationOutcome ok = TrySimulate(plant, MakeClock(1e-3, 1.0, 1e-3, 1e-3, "test"), quiet, x, u);
  CHECK(static_cast<bool>(ok));
  CHECK(x[0] == Approx(std::exp(-1.0)).epsilon(1e-10));
}

}  // namespace
}  // namespace derrick::sim
