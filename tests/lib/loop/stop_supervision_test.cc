// The emergency stops inside a case (stop_supervision.h): what the injected faults do to the plant
// and the sensors, how a frozen sensor is found, and how each category acts (6.4).

#include <cmath>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/loop/stop_supervision.h"

namespace derrick::loop {
namespace {

using supervisor::StopCategory;
constexpr double kH = 1e-3;  // s, the sample time

// A hook hoisting at 0.3 m/s (up is negative) and its readings, sample by sample.
struct Hoisting {
  double x = -20.0, v = -0.3;
  StopSensorValues At(double) const {
    StopSensorValues s;
    s.hook_position = x;
    s.hook_speed = v;
    s.hook_load = 5e5;
    s.drive_hook_load = 5e5;
    s.hook_speed_reference = v;
    return s;
  }
  void Advance() { x += v * kH; }
};

TEST_CASE("stops: a frozen speed channel is invisible at a steady speed and found once the hook slows",
          "[loop][estop]") {
  FaultSchedule f;
  f.enabled = true;
  f.sensor_freeze.time = 1.0;
  f.frozen = FrozenSensor::kHookSpeed;
  StopSupervision stops(f, kH);
  Hoisting hook;
  int k = 0;
  for (; k < 2000; ++k, hook.Advance()) REQUIRE(stops.Sample(k * kH, hook.At(k * kH)).active == StopCategory::kNone);
  CHECK(stops.hook_speed_reading() == -0.3);
  // The hook stops at sample 2000; the frozen reading says -0.3 m/s. The position's rate over the
  // step into sample 2000 is still -0.3 m/s, so the two channels part from sample 2001 on.
  hook.v = 0.0;
  int tripped = -1;
  for (; k < 3000 && tripped < 0; ++k, hook.Advance()) {
    if (stops.Sample(k * kH, hook.At(k * kH)).active != StopCategory::kNone) tripped = k;
  }
  REQUIRE(tripped > 0);
  CHECK(stops.outputs().trigger == supervisor::EmergencyCondition::kEncoderFailure);
  CHECK(stops.outputs().active == StopCategory::kCategory2BrakeOnly);
  // After sensor_check_time (0.2 s = 200 samples) of mismatch.
  CHECK(tripped == 2001 + 200);
}

TEST_CASE("stops: Cat 0 zeroes the drive and sets the brake over its set time, the top drive ramps down",
          "[loop][estop]") {
  FaultSchedule f;
  f.enabled = true;
  f.emergency_button.time = 0.5;
  f.brake_capacity = 1e5;
  f.brake_set_time = 0.3;
  f.top_drive_deceleration = 10.0;
  StopSupervision stops(f, kH);
  Hoisting hook;
  for (int k = 0; k < 500; ++k, hook.Advance()) stops.Sample(k * kH, hook.At(k * kH));
  CHECK(stops.DrawworksTorqueFactor(0.49) == 1.0);
  CHECK(stops.BrakeCapacity(0.49) == 0.0);
  stops.Sample(0.5, hook.At(0.5));
  CHECK(stops.outputs().active == StopCategory::kCategory0);
  CHECK(stops.DrawworksTorqueFactor(0.5) == 0.0);
  CHECK(stops.LimitHookReference(-0.3) == 0.0);
  // Linear rise of the brake: half at half the set time, all of it after.
  CHECK(stops.BrakeCapacity(0.65) == Approx(0.5e5));
  CHECK(stops.BrakeCapacity(0.9) == 1e5);
  // The top drive's reference from 20 rad/s at the stop, falling at 10 rad/s^2.
  CHECK(stops.LimitRotaryReference(0.5, 20.0) == 20.0);
  CHECK(stops.LimitRotaryReference(1.0, 20.0) == Approx(15.0));
  CHECK(stops.LimitRotaryReference(3.0, 20.0) == 0.0);
  REQUIRE(stops.Transitions().size() == 1);
  CHECK(stops.Transitions()[0].machine == "emergency_stops");
  CHECK(stops.Transitions()[0].to == "category_0");
}

TEST_CASE("stops: the faults' forces on the plant and the drive's share of the torque", "[loop][estop]") {
  FaultSchedule f;
  f.enabled = true;
  f.slack_cable = {1.0, 4e5};
  f.overload = {1.0, 8e4};
  f.overspeed = {2.0, 0.95};
  f.station_passed.time = 1.0;
  StopSupervision stops(f, kH);
  CHECK(stops.HookForce(0.9) == 0.0);
  CHECK(stops.HookForce(1.0) == -4e5);  // lifts the load (positive is down)
  CHECK(stops.TopDriveTorque(1.5) == -8e4);
  CHECK(stops.DrawworksTorqueFactor(1.9) == 1.0);
  CHECK(stops.DrawworksTorqueFactor(2.0) == Approx(0.05));
  // The station chart's input holds its value from the fault on.
  CHECK(stops.StationsPosition(0.5, -10.0) == -10.0);
  CHECK(stops.StationsPosition(1.0, -11.0) == -11.0);
  CHECK(stops.StationsPosition(1.5, -12.0) == -11.0);
}

TEST_CASE("stops: nonsensical faults are refused with the key named", "[loop][estop]") {
  FaultSchedule f;
  f.enabled = true;
  f.overspeed = {1.0, 1.5};
  CHECK_THROWS_WITH(StopSupervision(f, kH), Catch::Matchers::Contains("overspeed"));
  f = FaultSchedule{};
  f.sensor_freeze.time = 1.0;  // no sensor named
  CHECK_THROWS_AS(StopSupervision(f, kH), InputError);
  f = FaultSchedule{};
  f.slack_cable = {-1.0, 1e5};
  CHECK_THROWS_WITH(StopSupervision(f, kH), Catch::Matchers::Contains("slack_cable"));
}

}  // namespace
}  // namespace derrick::loop
