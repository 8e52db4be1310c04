// The sampled plant of an identified discrete-time model (sampled_speed_plant.h): run by the
// simulator between the model's instants, it takes the command at each instant, holds the model's
// speed until the next and integrates it into the hook position, against the model's own
// recursion; and its refusals.

#include "derrick/model/sampled_speed_plant.h"

#include <cmath>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/sim/simulator.h"

namespace derrick::model {
namespace {

// y(k+1) = a·y(k) + b·u(k), from y(0) = 0.
class FirstOrder final : public SampledModel<double> {
 public:
  FirstOrder(double a, double b) : a_(a), b_(b) {}
  double Output() const override { return y_; }
  void Advance(const double& u) override { y_ = a_ * y_ + b_ * u; }

 private:
  double a_, b_, y_ = 0.0;
};

// The command changes at every controller sample (1 ms), faster than the model's 10 ms.
double Command(double t) { return std::sin(7.0 * t) + 0.3 * std::cos(31.0 * t); }

struct CommandLoop {
  std::vector<double> speed, position;  // at every plant step, before it
  void Exogenous(int64_t, double, HoistInput<double>&) {}
  void Sample(int64_t, double t, const SampledSpeedPlant<double>::State&, HoistInput<double>& u) { u.motor_command = Command(t); }
  void Log(int64_t, double, const SampledSpeedPlant<double>::State& x, const HoistInput<double>&) {
    speed.push_back(x[0]);
    position.push_back(x[1]);
  }
};

TEST_CASE("the sampled plant holds the model's speed between its instants and integrates it", "[model][sampled]") {
  const double a = 0.9, b = 0.05, ts = 0.01, dt = 0.001;
  const SampledSpeedPlant<double> plant(std::make_unique<FirstOrder>(a, b), ts, dt, "test");
  REQUIRE(plant.steps_per_sample() == 10);
  sim::SimulationClock clock;
  clock.dt = dt;
  clock.duration = 1.0;
  clock.steps = 1000;
  clock.control_every = 1;
  clock.log_every = 1;
  auto x = plant.RestingState(-2.0);
  HoistInput<double> u{0.0, 0.0, 0.0};
  CommandLoop loop;
  sim::Simulate(plant, clock, loop, x, u);
  REQUIRE(loop.speed.size() == 1001);
  // The recursion on the command sampled at each instant kTs (the torque at the interval's start).
  double y = 0.0, p = -2.0;
  for (int k = 0; k < 100; ++k) {
    for (int i = 0; i < 10; ++i) {
      const int step = 10 * k + i;
      INFO("step " << step);
      CHECK(loop.speed[step] == y);  // held over the interval
      CHECK(loop.position[step] == Approx(p).margin(1e-14));
      p += y * dt;
    }
    y = a * y + b * Command(k * ts);
  }
  CHECK(loop.speed[1000] == Approx(y).epsilon(1e-15));
  CHECK(loop.position[1000] == Approx(p).margin(1e-13));
}

TEST_CASE("the sampled plant refuses a sample time that is not a whole number of steps", "[model][sampled]") {
  CHECK_THROWS_WITH(SampledSpeedPlant<double>(std::make_unique<FirstOrder>(0.9, 0.1), 0.0105, 0.001, "models.json, model 'm'"),
                    Catch::Contains("models.json, model 'm'") && Catch::Contains("not a whole number of simulation steps"));
  CHECK_THROWS_AS(SampledSpeedPlant<double>(std::make_unique<FirstOrder>(0.9, 0.1), 0.0005, 0.001, "m"), InputError);
  CHECK_NOTHROW(SampledSpeedPlant<double>(std::make_unique<FirstOrder>(0.9, 0.1), 0.02, 1e-4, "m"));
}

}  // namespace
}  // namespace derrick::model
