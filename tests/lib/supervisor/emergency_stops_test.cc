// Thesis 6.4 and 10.2.4: the emergency-stop chart. Each condition the thesis lists triggers its
// stop, and each stop commands its action: Category 0 (power removed: torque off and brake),
// Category 2 (controlled ramp-down with power), Category 2 brake only (torque zeroed, friction
// brake), soft trip (non-critical: normal stop, no new motion until reset).

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/supervisor/emergency_stops.h"

namespace derrick::supervisor {
namespace {

// Thresholds for every check, so that each condition can be provoked on its own.
EmergencyStopsParams Armed() {
  EmergencyStopsParams p;
  p.min_hook_load = 500.0;            // N, MinHookLoad
  p.topdrive_torque_limit = 2.0e4;    // N·m
  p.delta_p_max_change = 5.0e5;       // Pa
  p.delta_p_baseline_time = 10.0;
  p.torque_transfer_time = 0.5;
  p.lowering_speed = 0.01;
  p.following_tolerance = 0.05;
  p.following_time = 0.2;
  return p;
}

// A healthy rig hoisting at 0.3 m/s, everything in range.
EmergencyStopsInputs Healthy() {
  EmergencyStopsInputs in;
  in.hook_load = 1.0e4;
  in.topdrive_torque = 1.0e4;
  in.mud_delta_p = 2.0e6;
  in.circulating = true;
  in.hook_speed_reference = -0.3;
  in.hook_speed = -0.3;
  return in;
}

void CheckAction(const EmergencyStopsOutputs& o, StopCategory c) {
  CHECK(o.active == c);
  CHECK(o.motion_inhibited == (c != StopCategory::kNone));
  switch (c) {
    case StopCategory::kCategory0:
      CHECK(o.action == StopAction::kTorqueOffAndBrake);
      CHECK_FALSE(o.drive_power);
      CHECK_FALSE(o.torque_enabled);
      CHECK(o.brake_applied);
      CHECK(o.speed_limit == 0.0);
      break;
    case StopCategory::kCategory2BrakeOnly:
      CHECK(o.action == StopAction::kBrakeOnly);
      CHECK(o.drive_power);
      CHECK_FALSE(o.torque_enabled);
      CHECK(o.brake_applied);
      CHECK(o.speed_limit == 0.0);
      break;
    case StopCategory::kCategory2:
      CHECK(o.action == StopAction::kControlledRampDown);
      CHECK(o.drive_power);
      CHECK(o.torque_enabled);
      CHECK_FALSE(o.brake_applied);
      CHECK(std::isfinite(o.speed_limit));
      break;
    case StopCategory::kSoftTrip:
      CHECK(o.action == StopAction::kSoftTrip);
      CHECK(o.drive_power);
      CHECK(o.torque_enabled);
      CHECK_FALSE(o.brake_applied);
      CHECK(std::isfinite(o.speed_limit));
      break;
    case StopCategory::kNone:
      CHECK(o.action == StopAction::kNone);
      CHECK(o.torque_enabled);
      CHECK(std::isinf(o.speed_limit));
      break;
  }
}

TEST_CASE("6.4/10.2.4 each emergency-stop condition triggers its stop", "[supervisor][estop]") {
  EmergencyStops estop(Armed());
  constexpr double kDt = 0.01;
  double t = 0.0;
  EmergencyStopsInputs in = Healthy();
  for (; t < 1.0; t += kDt) CheckAction(estop.Step(in, t), StopCategory::kNone);

  EmergencyCondition condition{};
  StopCategory expected{};
  double hold = 0.0;  // how long the condition must persist before it trips, s
  SECTION("6.4/10.2.4 operator's emergency stop pushbutton is pressed → Category 0") {
    in.emergency_button = true;
    condition = EmergencyCondition::kEmergencyButton;
    expected = StopCategory::kCategory0;
  }
  SECTION("6.4/10.2.4 hook load decreasing below the operator's value (MinHookLoad) → Category 2") {
    in.hook_load = 400.0;
    condition = EmergencyCondition::kHookLoadLow;
    expected = StopCategory::kCategory2;
  }
  SECTION("6.4 topdrive torque exceeds the operator's limit → Category 2") {
    in.topdrive_torque = -2.5e4;  // either direction
    condition = EmergencyCondition::kTopdriveTorqueHigh;
    expected = StopCategory::kCategory2;
  }
  SECTION("6.4 mud pressure difference on bit: a larger rise than the determined value → soft trip") {
    in.mud_delta_p = 2.0e6 + 6.0e5;
    condition = EmergencyCondition::kMudDeltaPChange;
    expected = StopCategory::kSoftTrip;
  }
  SECTION("6.4 mud pressure difference on bit: a larger fall than the determined value → soft trip") {
    in.mud_delta_p = 2.0e6 - 6.0e5;
    condition = EmergencyCondition::kMudDeltaPChange;
    expected = StopCategory::kSoftTrip;
  }
  SECTION("6.4 torque transfer brake → motors: travelling torque reached, drum not hoisting → Cat 2 brake only") {
    in.torque_transfer = true;
    in.hook_speed_reference = 0.0;
    in.hook_speed = 0.0;
    in.travelling_torque = 5.0e3;
    in.motor_torque = 5.0e3;
    condition = EmergencyCondition::kTorqueTransferFailure;
    expected = StopCategory::kCategory2BrakeOnly;
    hold = 0.5;
  }
  SECTION("6.4 travelling block lowering when commanding hoist → Category 0") {
    in.hook_speed_reference = -0.3;
    in.hook_speed = 0.02;
    // Not following either, but that one needs 0.2 s to persist; Cat 0 comes at once and outranks it.
    condition = EmergencyCondition::kLoweringWhileHoisting;
    expected = StopCategory::kCategory0;
  }
  SECTION("6.4 encoder failed → Category 2 brake only") {
    in.encoder_ok = false;
    condition = EmergencyCondition::kEncoderFailure;
    expected = StopCategory::kCategory2BrakeOnly;
  }
  SECTION("6.4 encoder failed, seen as a non-finite speed → Category 2 brake only") {
    in.hook_speed = std::numeric_limits<double>::quiet_NaN();
    condition = EmergencyCondition::kEncoderFailure;
    expected = StopCategory::kCategory2BrakeOnly;
  }
  SECTION("6.4 load cell failed → Category 2") {
    in.load_cell_ok = false;
    condition = EmergencyCondition::kLoadCellFailure;
    expected = StopCategory::kCategory2;
  }
  SECTION("6.4 hook speed not following the joystick reference → Category 2") {
    in.hook_speed = -0.2;  // 0.1 m/s short of −0.3
    condition = EmergencyCondition::kSpeedNotFollowing;
    expected = StopCategory::kCategory2;
    hold = 0.2;
  }
  SECTION("10.2.1 joystick fault (derrick's addition to the 6.4 list) → soft trip") {
    in.joystick_fault = true;
    condition = EmergencyCondition::kJoystickFault;
    expected = StopCategory::kSoftTrip;
  }

  const double t_on = t;
  EmergencyStopsOutputs o;
  // A persistence time must pass first; before it the rig runs normally.
  for (; t < t_on + hold - 0.5 * kDt; t += kDt) CheckAction(estop.Step(in, t), StopCategory::kNone);
  o = estop.Step(in, t);
  CheckAction(o, expected);
  CHECK(o.trigger == condition);
  CHECK(o.Holds(condition));
  REQUIRE(estop.log().size() == 1);
  const auto& e = estop.log().back();
  CHECK(e.from == StopCategory::kNone);
  CHECK(e.to == expected);
  CHECK(e.cause == ToString(condition));
  CHECK(e.time == Approx(t_on + hold).margin(1e-9));
  CHECK_FALSE(ThesisWording(condition).empty());

  // Latched: the condition going away does not end the stop; a reset at rest does.
  EmergencyStopsInputs calm = Healthy();
  calm.hook_speed_reference = 0.0;
  calm.hook_speed = 0.0;
  t += kDt;
  CHECK(estop.Step(calm, t).active == expected);
  calm.reset = true;
  t += kDt;
  CheckAction(estop.Step(calm, t), StopCategory::kNone);
  CHECK(estop.log().back().cause == "reset by operator");
}

TEST_CASE("6.4 a Category 2 stop ramps the speed bound down with power kept, a soft trip ramps slower",
          "[supervisor][estop]") {
  EmergencyStopsParams p = Armed();
  p.category2_deceleration = 1.0;
  p.soft_trip_deceleration = 0.25;
  EmergencyStops estop(p);
  EmergencyStopsInputs in = Healthy();
  estop.Step(in, 0.0);
  in.joystick_fault = true;  // soft trip at 0.1 s, from 0.3 m/s
  CHECK(estop.Step(in, 0.1).speed_limit == Approx(0.3));
  CHECK(estop.Step(in, 0.5).speed_limit == Approx(0.3 - 0.25 * 0.4));
  CHECK(estop.Step(in, 0.5).LimitSpeed(-0.3) == Approx(-0.2));
  // Escalation to Category 2 continues from the current bound at the faster rate.
  in.load_cell_ok = false;
  EmergencyStopsOutputs o = estop.Step(in, 0.6);
  CHECK(o.active == StopCategory::kCategory2);
  CHECK(o.speed_limit == Approx(0.3 - 0.25 * 0.5));
  o = estop.Step(in, 0.7);
  CHECK(o.speed_limit == Approx(0.175 - 0.1));
  CHECK(estop.Step(in, 2.0).speed_limit == 0.0);
  CHECK(estop.log().size() == 2);
  CHECK(estop.log().entries()[1].from == StopCategory::kSoftTrip);
  CHECK(estop.log().entries()[1].cause == "load cell failed");
}

TEST_CASE("6.4 the most severe condition wins, a lesser one during a stop changes nothing", "[supervisor][estop]") {
  EmergencyStops estop(Armed());
  EmergencyStopsInputs in = Healthy();
  in.emergency_button = true;
  in.load_cell_ok = false;
  EmergencyStopsOutputs o = estop.Step(in, 0.0);
  CHECK(o.active == StopCategory::kCategory0);
  CHECK(o.trigger == EmergencyCondition::kEmergencyButton);
  CHECK(o.Holds(EmergencyCondition::kLoadCellFailure));
  in.emergency_button = false;
  in.joystick_fault = true;
  CHECK(estop.Step(in, 0.1).active == StopCategory::kCategory0);
  CHECK(estop.log().size() == 1);
}

TEST_CASE("6.4 a reset is refused while a condition holds or the hook moves", "[supervisor][estop]") {
  EmergencyStops estop(Armed());
  EmergencyStopsInputs in = Healthy();
  in.emergency_button = true;
  in.reset = true;
  estop.Step(in, 0.0);
  CHECK(estop.Step(in, 0.1).active == StopCategory::kCategory0);  // button still pressed
  in.emergency_button = false;
  in.hook_speed_reference = 0.05;
  in.hook_speed = 0.05;  // still coasting down
  CHECK(estop.Step(in, 0.2).active == StopCategory::kCategory0);
  in.hook_speed_reference = 0.0;
  in.hook_speed = 0.0;
  CHECK(estop.Step(in, 0.3).active == StopCategory::kNone);
}

TEST_CASE("6.4 categories are configurable, kNone disables a check", "[supervisor][estop]") {
  EmergencyStopsParams p = Armed();
  p.category[static_cast<int>(EmergencyCondition::kHookLoadLow)] = StopCategory::kNone;
  p.category[static_cast<int>(EmergencyCondition::kJoystickFault)] = StopCategory::kCategory0;
  EmergencyStops estop(p);
  EmergencyStopsInputs in = Healthy();
  in.hook_load = 0.0;
  EmergencyStopsOutputs o = estop.Step(in, 0.0);
  CHECK(o.active == StopCategory::kNone);
  CHECK_FALSE(o.Holds(EmergencyCondition::kHookLoadLow));
  in.joystick_fault = true;
  CHECK(estop.Step(in, 0.1).active == StopCategory::kCategory0);
}

TEST_CASE("6.4 the mud ΔP baseline follows a slow drift without tripping", "[supervisor][estop]") {
  EmergencyStops estop(Armed());  // 5e5 Pa band, 10 s baseline
  EmergencyStopsInputs in = Healthy();
  // +1e6 Pa over 100 s (1e4 Pa/s): the low-pass lags by rate·T = 1e5 Pa, well inside the band.
  for (double t = 0.0; t < 100.0; t += 0.01) {
    in.mud_delta_p = 2.0e6 + 1.0e4 * t;
    REQUIRE(estop.Step(in, t).active == StopCategory::kNone);
  }
  // Pumps off and on again: the baseline restarts from the new level.
  in.circulating = false;
  estop.Step(in, 100.0);
  in.circulating = true;
  in.mud_delta_p = 0.5e6;
  CHECK(estop.Step(in, 100.01).active == StopCategory::kNone);
}

TEST_CASE("derrick's conditions beyond the 6.4 list: power loss, overspeed, a travel stop passed", "[supervisor][estop]") {
  EmergencyStopsParams p = Armed();
  p.overspeed_limit = 0.5;       // m/s
  p.top_stop = -30.0;            // TTS, m (up is negative)
  p.bottom_stop = -0.3;          // DTS, m
  p.station_pass_speed = 0.05;   // m/s
  EmergencyStops estop(p);
  EmergencyStopsInputs in = Healthy();  // hoisting at 0.3 m/s
  in.hook_position = -20.0;
  CheckAction(estop.Step(in, 0.0), StopCategory::kNone);

  SECTION("the drive reports its power lost -> Category 0") {
    in.drive_power_ok = false;
    const EmergencyStopsOutputs o = estop.Step(in, 0.01);
    CheckAction(o, StopCategory::kCategory0);
    CHECK(o.trigger == EmergencyCondition::kPowerLoss);
  }
  SECTION("|v| above the overspeed limit, either way -> Category 2 brake only; at the limit it does not trip") {
    in.hook_speed = in.hook_speed_reference = 0.5;  // lowering exactly at the limit
    CheckAction(estop.Step(in, 0.01), StopCategory::kNone);
    in.hook_speed = in.hook_speed_reference = -0.51;
    const EmergencyStopsOutputs o = estop.Step(in, 0.02);
    CheckAction(o, StopCategory::kCategory2BrakeOnly);
    CHECK(o.trigger == EmergencyCondition::kOverspeed);
  }
  SECTION("beyond TTS still hoisting faster than the pass speed -> Category 2 brake only") {
    in.hook_position = -30.01;
    const EmergencyStopsOutputs o = estop.Step(in, 0.01);
    CheckAction(o, StopCategory::kCategory2BrakeOnly);
    CHECK(o.trigger == EmergencyCondition::kStationPassed);
  }
  SECTION("beyond TTS creeping on (after a joystick reset, 6.2), or moving back down: no stop") {
    in.hook_position = -30.01;
    in.hook_speed = in.hook_speed_reference = -0.04;
    CheckAction(estop.Step(in, 0.01), StopCategory::kNone);
    in.hook_speed = in.hook_speed_reference = 0.3;
    CheckAction(estop.Step(in, 0.02), StopCategory::kNone);
  }
  SECTION("beyond DTS lowering at speed -> Category 2 brake only") {
    in.hook_position = -0.29;
    in.hook_speed = in.hook_speed_reference = 0.2;
    const EmergencyStopsOutputs o = estop.Step(in, 0.01);
    CheckAction(o, StopCategory::kCategory2BrakeOnly);
    CHECK(o.trigger == EmergencyCondition::kStationPassed);
  }
}

TEST_CASE("6.4 emergency-stop parameters are validated", "[supervisor][estop]") {
  EmergencyStopsParams p;
  p.category2_deceleration = 0.0;
  CHECK_THROWS_AS(EmergencyStops(p), InputError);
  p = EmergencyStopsParams{};
  p.following_time = -1.0;
  CHECK_THROWS_AS(EmergencyStops(p), InputError);
  p = EmergencyStopsParams{};
  p.top_stop = 1.0;
  p.bottom_stop = 0.0;  // TTS below DTS
  CHECK_THROWS_AS(EmergencyStops(p), InputError);
  p = EmergencyStopsParams{};
  p.overspeed_limit = -1.0;
  CHECK_THROWS_AS(EmergencyStops(p), InputError);
  CHECK(ToString(StopCategory::kCategory2BrakeOnly) == "category_2_brake_only");
  CHECK(ToString(StopAction::kTorqueOffAndBrake) == "torque_off_and_brake");
}

}  // namespace
}  // namespace derrick::supervisor
