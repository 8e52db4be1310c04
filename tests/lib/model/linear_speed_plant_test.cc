// The identified-model plant of the vertical loop (linear_speed_plant.h) against analytic step
// responses of its transfer function, and its refusals.

#include "derrick/model/linear_speed_plant.h"

#include <cmath>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/sim/rk4.h"

namespace derrick::model {
namespace {

// x(t) of the plant under a constant command u from rest, RK4 at dt.
LinearSpeedPlant<double>::State StepResponse(const LinearSpeedPlant<double>& plant, double u, double t, double dt) {
  sim::Rk4<LinearSpeedPlant<double>> rk4(plant.num_states());
  auto x = plant.RestingState(-1.0);
  const HoistInput<double> in{u, 0.0, 0.0};
  for (int k = 0; k < static_cast<int>(std::lround(t / dt)); ++k) rk4.Step(plant, in, dt, x);
  return x;
}

TEST_CASE("a first-order identified model follows b/(s + a): v = (b u / a)(1 - exp(-a t)), and p integrates v") {
  const double a = 2.0, b = -3.0, u = 0.5, t = 1.5;
  const LinearSpeedPlant<double> plant({2.0 * b}, {2.0, 2.0 * a}, "test");  // unnormalised on purpose
  REQUIRE(plant.order() == 1);
  const auto x = StepResponse(plant, u, t, 1e-3);
  const double v = b * u / a * (1.0 - std::exp(-a * t));
  const double p = -1.0 + b * u / a * (t - (1.0 - std::exp(-a * t)) / a);
  CHECK(x[0] == Approx(v).epsilon(1e-10));
  CHECK(x[1] == Approx(p).epsilon(1e-10));
}

TEST_CASE("a second-order identified model (observable canonical form) settles at its DC gain bn/an") {
  // G(s) = (s + 4)/(s² + 3 s + 2) = 3/(s + 1) − 2/(s + 2): v = 3u(1 − e^−t) − u(1 − e^−2t).
  const LinearSpeedPlant<double> plant({1.0, 4.0}, {1.0, 3.0, 2.0}, "test");
  const double u = 2.0, t = 2.0;
  const auto x = StepResponse(plant, u, t, 1e-3);
  CHECK(x[0] == Approx(3.0 * u * (1.0 - std::exp(-t)) - u * (1.0 - std::exp(-2.0 * t))).epsilon(1e-9));
  CHECK(StepResponse(plant, u, 40.0, 1e-2)[0] == Approx(u * 4.0 / 2.0).epsilon(1e-9));
}

TEST_CASE("the identified-model plant refuses a model that is not strictly proper or not finite") {
  CHECK_THROWS_AS(LinearSpeedPlant<double>({1.0, 2.0}, {1.0, 3.0}, "m"), InputError);  // biproper
  CHECK_THROWS_AS(LinearSpeedPlant<double>({1.0}, {0.0, 1.0}, "m"), InputError);       // leading zero
  CHECK_THROWS_AS(LinearSpeedPlant<double>({NAN}, {1.0, 1.0}, "m"), InputError);
  CHECK_THROWS_WITH(LinearSpeedPlant<double>({1.0, 2.0}, {1.0, 3.0}, "models.json, model 'x'"),
                    Catch::Contains("models.json, model 'x': the model is not strictly proper"));
}

}  // namespace
}  // namespace derrick::model
