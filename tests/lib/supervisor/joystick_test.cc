// Thesis 6.1 and 10.2.1: the joystick chart (dead-man, middle/forward/backward contacts, fault),
// and the speed request VSL = VSLmax·RJS·Ws0/Ws of (5.68).

#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/supervisor/joystick.h"
#include "derrick/units/units.h"

namespace derrick::supervisor {
namespace {

JoystickInputs Centred(bool dead_man = true) {
  JoystickInputs in;
  in.dead_man = dead_man;
  return in;
}
JoystickInputs Forward(double ratio, bool dead_man = true) {
  JoystickInputs in;
  in.dead_man = dead_man;
  in.middle = false;
  in.forward = true;
  in.ratio = ratio;
  return in;
}
JoystickInputs Backward(double ratio, bool dead_man = true) {
  JoystickInputs in = Forward(ratio, dead_man);
  in.forward = false;
  in.backward = true;
  return in;
}

const double kVslField = 120.0 * units::kFeetPerMinute;  // Appendix A, VSLmax

TEST_CASE("6.1/10.2.1 joystick: positions map to the (5.68) speed request only with the dead-man held",
          "[supervisor][joystick]") {
  Joystick js(JoystickParams{.vsl_max = kVslField});
  double t = 0.0;
  CHECK(js.Step(Centred(false), t).state == JoystickState::kReleased);
  JoystickOutputs o = js.Step(Centred(), t += 0.01);
  CHECK(o.state == JoystickState::kMiddle);
  CHECK(o.at_middle);
  CHECK(o.drive_enable);
  CHECK(o.speed_request == 0.0);

  o = js.Step(Forward(0.5), t += 0.01);
  CHECK(o.state == JoystickState::kForward);
  CHECK(o.ratio == 0.5);
  CHECK(o.speed_request == Approx(0.5 * kVslField).epsilon(1e-12));  // forward lowers: positive down

  // (5.68): a heavy string scales the level by Ws0/Ws; 9.5.4 sees 40 of 120 ft/min with 100 pipes.
  JoystickInputs heavy = Forward(1.0);
  heavy.weight_scale = 1.0 / 3.0;
  CHECK(js.Step(heavy, t += 0.01).speed_request == Approx(40.0 * units::kFeetPerMinute).epsilon(1e-12));

  o = js.Step(Backward(-1.0), t += 0.01);
  CHECK(o.state == JoystickState::kBackward);
  CHECK(o.speed_request == Approx(-kVslField).epsilon(1e-12));  // hoisting is negative

  SECTION("dead-man release stops motion at once") {
    o = js.Step(Backward(-1.0, /*dead_man=*/false), t += 0.01);
    CHECK(o.state == JoystickState::kReleased);
    CHECK(o.speed_request == 0.0);
    CHECK_FALSE(o.drive_enable);
    CHECK(js.log().back().cause == "dead-man released");
    // Pressing it again with the handle still pulled back does not move the hook (10.2.1: the button
    // is there "to prevent the inadvertent impacts"); centring first re-arms it.
    o = js.Step(Backward(-1.0), t += 0.01);
    CHECK(o.state == JoystickState::kReleased);
    CHECK(o.speed_request == 0.0);
    CHECK(js.Step(Centred(), t += 0.01).state == JoystickState::kMiddle);
    CHECK(js.Step(Backward(-1.0), t += 0.01).speed_request == Approx(-kVslField));
  }

  SECTION("every transition is logged with its time and cause") {
    const auto& e = js.log().entries();
    REQUIRE(e.size() == 3);
    CHECK(e[0].from == JoystickState::kReleased);
    CHECK(e[0].to == JoystickState::kMiddle);
    CHECK(e[0].cause == "dead-man pressed, handle centred");
    CHECK(e[0].time == Approx(0.01));
    CHECK(e[1].to == JoystickState::kForward);
    CHECK(e[1].cause == "forward contact closed");
    CHECK(e[2].from == JoystickState::kForward);
    CHECK(e[2].to == JoystickState::kBackward);
    CHECK(e[2].cause == "backward contact closed");
    CHECK(ToString(e[2].to) == "backward");
  }
}

TEST_CASE("6.1 joystick: a forward-hoists handle reverses the request sign", "[supervisor][joystick]") {
  Joystick js(JoystickParams{.vsl_max = 1.0, .forward_hoists = true});
  js.Step(Centred(), 0.0);
  CHECK(js.Step(Forward(0.25), 0.01).speed_request == Approx(-0.25));
}

TEST_CASE("10.2.1 joystick: the ratio from the analog voltage, half supply in the middle", "[supervisor][joystick]") {
  CHECK(JoystickRatioFromVoltage(5.0, 10.0) == 0.0);
  CHECK(JoystickRatioFromVoltage(10.0, 10.0) == 1.0);
  CHECK(JoystickRatioFromVoltage(0.0, 10.0) == -1.0);
  CHECK(JoystickRatioFromVoltage(7.5, 10.0) == 0.5);
}

TEST_CASE("10.2.1 joystick: out of the three states is the fault state, and it latches",
          "[supervisor][joystick]") {
  const double delay = 0.05;
  Joystick js(JoystickParams{.vsl_max = 1.0, .fault_delay = delay});
  js.Step(Centred(), 0.0);
  js.Step(Forward(1.0), 0.01);

  JoystickInputs bad = Forward(1.0);
  const char* expected_cause = "";
  SECTION("two contacts closed") {
    bad.middle = true;
    expected_cause = "several contacts closed";
  }
  SECTION("no contact closed") {
    bad.forward = false;
    expected_cause = "no contact closed";
  }
  SECTION("analog disagrees with the closed contact") {
    bad.ratio = -0.8;
    expected_cause = "analog backward with forward contact";
  }
  SECTION("analog off centre with the middle contact") {
    bad = Centred();
    bad.ratio = 0.6;
    expected_cause = "analog off centre with middle contact";
  }
  SECTION("analog out of range (wire break at the supply)") {
    bad.ratio = 1.5;
    expected_cause = "analog signal out of range";
  }
  SECTION("analog not finite") {
    bad.ratio = std::numeric_limits<double>::quiet_NaN();
    expected_cause = "analog signal not finite";
  }

  // Contacts in transit: shorter than the delay is no fault, and the state holds.
  CHECK(js.Step(bad, 0.02).state == JoystickState::kForward);
  CHECK(js.Step(bad, 0.02 + 0.5 * delay).state == JoystickState::kForward);
  const JoystickOutputs o = js.Step(bad, 0.02 + delay);
  CHECK(o.state == JoystickState::kFault);
  CHECK(o.speed_request == 0.0);
  CHECK_FALSE(o.drive_enable);
  CHECK(js.log().back().cause == expected_cause);

  // Latched: healthy inputs alone do not clear it, nor a reset with the handle deflected.
  CHECK(js.Step(Forward(1.0), 0.2).state == JoystickState::kFault);
  JoystickInputs reset_deflected = Forward(1.0);
  reset_deflected.fault_reset = true;
  CHECK(js.Step(reset_deflected, 0.21).state == JoystickState::kFault);
  JoystickInputs reset_centred = Centred();
  reset_centred.fault_reset = true;
  CHECK(js.Step(reset_centred, 0.22).state == JoystickState::kMiddle);
  CHECK(js.log().back().cause == "fault reset, handle centred");
}

TEST_CASE("6.1 joystick: a transient shorter than the fault delay is not a fault", "[supervisor][joystick]") {
  Joystick js(JoystickParams{.vsl_max = 1.0, .fault_delay = 0.05});
  js.Step(Centred(), 0.0);
  JoystickInputs transit = Centred();
  transit.middle = false;  // break-before-make between middle and forward
  js.Step(transit, 0.01);
  js.Step(transit, 0.04);
  CHECK(js.Step(Forward(0.3), 0.05).state == JoystickState::kForward);
  CHECK(js.log().size() == 2);
}

TEST_CASE("6.1 joystick: bad parameters throw InputError", "[supervisor][joystick]") {
  CHECK_THROWS_AS(Joystick(JoystickParams{.vsl_max = 0.0}), InputError);
  CHECK_THROWS_AS(Joystick(JoystickParams{.vsl_max = 1.0, .analog_tolerance = 1.0}), InputError);
  CHECK_THROWS_AS(Joystick(JoystickParams{.vsl_max = 1.0, .fault_delay = -1.0}), InputError);
}

}  // namespace
}  // namespace derrick::supervisor
