// Thesis 6.3 and 10.2.3: the operating modes TPC, TVC, DVC, RVC and BRVC (chapter 4), the drilling
// initiation with the drawworks wait time DWT (5.4, 9.5.5), and TPC toward a position (9.5.3).

#include <cmath>
#include <string_view>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/supervisor/operation_modes.h"
#include "derrick/units/units.h"

namespace derrick::supervisor {
namespace {

constexpr double kDt = 1e-3;

TEST_CASE("5.4/9.5.5 drilling initiation: the hook waits DWT with the top drive turning, then lowers at the ROP",
          "[supervisor][modes]") {
  // Appendix A field 0.1 s, 9.5.5 0.3 s, prototype 0.02 s.
  const double dwt = GENERATE(kFieldDrawworksWaitTime, kScenarioDrawworksWaitTime, kPrototypeDrawworksWaitTime);
  OperationModes modes(OperationModesParams{.dwt = dwt});
  OperationModesInputs in;
  in.rop_reference = 3.0 * units::kFeetPerMinute;
  in.rpm_reference = 60.0 * units::kRpm;

  // 9.5.5: tripping to the desired position until t = 2 s, then at rest; drilling requested at 2.5 s.
  in.requested = OperationMode::kTvc;
  in.joystick_speed = 0.5;
  in.hook_speed = 0.0;
  double t = 0.0;
  CHECK(modes.Step(in, t).state == OperationState::kTvc);
  in.hook_speed = 0.5;
  for (; t < 2.0; t += kDt) {
    const OperationModesOutputs o = modes.Step(in, t);
    CHECK(o.rotary_speed_reference == 0.0);  // tripping does not rotate
  }
  in.joystick_speed = 0.0;
  in.hook_speed = 0.0;
  for (; t < 2.5 - 0.5 * kDt; t += kDt) modes.Step(in, t);

  in.requested = OperationMode::kDvc;
  const double t_init = t;
  OperationModesOutputs o = modes.Step(in, t);
  CHECK(o.state == OperationState::kDrillingInitiation);
  CHECK(o.hook_speed_request == 0.0);
  CHECK(o.rotary_speed_reference == in.rpm_reference);
  CHECK(o.dwt_remaining == Approx(dwt));
  double t_lowering = -1.0;
  for (t += kDt; t < t_init + 1.0; t += kDt) {
    o = modes.Step(in, t);
    if (o.drilling && t_lowering < 0.0) t_lowering = t;
    if (!o.drilling) {
      CHECK(o.hook_speed_request == 0.0);
      CHECK(o.rotary_speed_reference == in.rpm_reference);
    }
  }
  // Lowering starts DWT after the initiation, to within one sample.
  CHECK(t_lowering - t_init == Approx(dwt).margin(1.01 * kDt));
  CHECK(o.state == OperationState::kDvc);
  CHECK(o.vertical == VerticalControl::kVelocity);
  CHECK(o.hook_speed_request == Approx(in.rop_reference));

  const auto& e = modes.log().entries();
  REQUIRE(e.size() == 3);
  CHECK(e[0].cause == "operator selected TVC");
  CHECK(e[1].from == OperationState::kTvc);
  CHECK(e[1].to == OperationState::kDrillingInitiation);
  CHECK(e[1].cause == "drilling initiated");
  CHECK(e[1].time == Approx(2.5).margin(kDt));
  CHECK(e[2].to == OperationState::kDvc);
  CHECK(e[2].cause == "DWT elapsed");
  CHECK(e[2].time - e[1].time == Approx(dwt).margin(1.01 * kDt));
}

TEST_CASE("6.3 modes: a mode is entered only at rest, stopping and leaving drilling are always allowed",
          "[supervisor][modes]") {
  OperationModes modes(OperationModesParams{});
  OperationModesInputs in;
  in.requested = OperationMode::kTvc;
  modes.Step(in, 0.0);
  in.hook_speed = 0.2;  // moving
  in.requested = OperationMode::kRvc;
  OperationModesOutputs o = modes.Step(in, 0.1);
  CHECK(o.request_rejected);
  CHECK(o.state == OperationState::kTvc);
  in.hook_speed = 0.0;
  o = modes.Step(in, 0.2);
  CHECK_FALSE(o.request_rejected);
  CHECK(o.state == OperationState::kRvc);
  CHECK(modes.log().back().cause == "operator selected RVC");

  in.requested = OperationMode::kDvc;
  modes.Step(in, 0.3);
  modes.Step(in, 0.5);
  REQUIRE(modes.state() == OperationState::kDvc);
  in.hook_speed = 0.01;  // feeding the bit
  in.requested = OperationMode::kTvc;
  o = modes.Step(in, 0.6);
  CHECK(o.state == OperationState::kTvc);
  CHECK(modes.log().back().cause == "drilling stopped by operator");

  in.hook_speed = 0.3;
  in.requested = OperationMode::kIdle;
  CHECK(modes.Step(in, 0.7).state == OperationState::kIdle);
  CHECK(modes.log().back().cause == "operator selected idle");
}

TEST_CASE("4.3/4.4/5.7 reaming lowers only and back-reaming hoists only, both rotating", "[supervisor][modes]") {
  OperationModes modes(OperationModesParams{});
  OperationModesInputs in;
  in.rpm_reference = 10.0;
  in.requested = OperationMode::kRvc;
  in.joystick_speed = 0.4;
  OperationModesOutputs o = modes.Step(in, 0.0);
  CHECK(o.hook_speed_request == 0.4);
  CHECK(o.rotary_speed_reference == 10.0);
  in.joystick_speed = -0.4;
  CHECK(modes.Step(in, 0.1).hook_speed_request == 0.0);

  in.requested = OperationMode::kBrvc;
  o = modes.Step(in, 0.2);
  CHECK(o.state == OperationState::kBrvc);
  CHECK(o.hook_speed_request == -0.4);
  CHECK(o.rotary_speed_reference == 10.0);
  in.joystick_speed = 0.4;
  CHECK(modes.Step(in, 0.3).hook_speed_request == 0.0);

  in.requested = OperationMode::kTvc;
  o = modes.Step(in, 0.4);
  CHECK(o.hook_speed_request == 0.4);
  CHECK(o.rotary_speed_reference == 0.0);
}

TEST_CASE("9.5.3 TPC: the joystick moves the hook only toward the position reference, and it stops there",
          "[supervisor][modes]") {
  OperationModes modes(OperationModesParams{});
  OperationModesInputs in;
  in.requested = OperationMode::kTpc;
  in.hook_position = -50.0 * units::kFoot;
  in.position_reference = -53.0 * units::kFoot;  // 3 ft up
  const double v = 120.0 * units::kFeetPerMinute;
  double x = in.hook_position;
  double t = 0.0;
  // Pressed on the wrong side (down) until 0.5 s: the hook does not move.
  for (; t < 0.5; t += kDt) {
    in.hook_position = x;
    in.joystick_speed = v;
    const OperationModesOutputs o = modes.Step(in, t);
    CHECK(o.vertical == VerticalControl::kPosition);
    CHECK(o.position_reference == in.position_reference);
    x += o.hook_speed_request * kDt;
  }
  CHECK(x == -50.0 * units::kFoot);
  // Then on the true side (up at −120 ft/min): it moves and stops at the reference.
  for (; t < 3.0; t += kDt) {
    in.hook_position = x;
    in.joystick_speed = -v;
    x += modes.Step(in, t).hook_speed_request * kDt;
  }
  CHECK(std::abs(x - in.position_reference) <= modes.params().position_tolerance + v * kDt);
  CHECK(x >= in.position_reference - v * kDt);

  OperationModes no_reference(OperationModesParams{});
  in.position_reference = std::nan("");
  CHECK(no_reference.Step(in, 0.0).request_rejected);
}

TEST_CASE("10.2.3 prototype: only TPC, TVC and DVC exist", "[supervisor][modes]") {
  OperationModes modes(OperationModesParams{.dwt = kPrototypeDrawworksWaitTime, .prototype = true});
  OperationModesInputs in;
  in.requested = OperationMode::kRvc;
  CHECK(modes.Step(in, 0.0).request_rejected);
  in.requested = OperationMode::kBrvc;
  CHECK(modes.Step(in, 0.1).request_rejected);
  CHECK(modes.state() == OperationState::kIdle);
  in.requested = OperationMode::kDvc;
  CHECK(modes.Step(in, 0.2).state == OperationState::kDrillingInitiation);
}

TEST_CASE("6.3/6.4 modes: an emergency stop ends the mode, and drilling must be initiated again",
          "[supervisor][modes]") {
  OperationModes modes(OperationModesParams{.dwt = 0.3});
  OperationModesInputs in;
  in.requested = OperationMode::kDvc;
  in.rop_reference = 0.01;
  modes.Step(in, 0.0);
  modes.Step(in, 0.4);
  REQUIRE(modes.state() == OperationState::kDvc);
  in.emergency_stop = true;
  OperationModesOutputs o = modes.Step(in, 0.5);
  CHECK(o.state == OperationState::kIdle);
  CHECK(o.hook_speed_request == 0.0);
  CHECK(o.vertical == VerticalControl::kHold);
  CHECK(modes.log().back().cause == "emergency stop");
  CHECK(modes.Step(in, 0.6).state == OperationState::kIdle);  // held while the stop is active
  in.emergency_stop = false;
  CHECK(modes.Step(in, 0.7).state == OperationState::kDrillingInitiation);
  CHECK(modes.Step(in, 0.8).hook_speed_request == 0.0);
  CHECK(modes.Step(in, 1.0).state == OperationState::kDvc);
}

TEST_CASE("6.3 modes: bad parameters throw InputError, names", "[supervisor][modes]") {
  CHECK_THROWS_AS(OperationModes(OperationModesParams{.dwt = -0.1}), InputError);
  CHECK_THROWS_AS(OperationModes(OperationModesParams{.standstill_speed = 0.0}), InputError);
  CHECK(ToString(OperationMode::kBrvc) == "BRVC");
  CHECK(ToString(OperationState::kDrillingInitiation) == "drilling_initiation");
}

}  // namespace
}  // namespace derrick::supervisor
