// Thesis 6.2, 10.2.2, 5.3 and the scenarios 9.5.1 (upward) and 9.5.2 (downward tripping): the hook
// stops at TTS/DTS, moves again only after a joystick reset, and never passes TTL/DTL without the
// override button.

#include <algorithm>
#include <functional>
#include <string_view>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "derrick/supervisor/joystick.h"
#include "derrick/supervisor/travel_stations.h"
#include "derrick/units/units.h"

namespace derrick::supervisor {
namespace {

constexpr double kDt = 1e-3;  // supervisor sample, s
const double kVsl = 120.0 * units::kFeetPerMinute;

// What the driller does with the handle at time t.
struct Operator {
  double ratio = 0.0;  // RJS, 0 = centred
  bool override_button = false;
};

JoystickInputs Handle(double ratio) {
  JoystickInputs in;
  in.dead_man = true;
  in.ratio = ratio;
  in.middle = ratio == 0.0;
  in.forward = ratio > 0.0;
  in.backward = ratio < 0.0;
  return in;
}

// Joystick → travel stations → an ideal hook x += v·dt: a kinematic stand-in for the hoist, which
// is all the station logic needs.
struct Rig {
  Joystick joystick{JoystickParams{.vsl_max = kVsl}};
  TravelStations stations;
  double x;
  double v = 0.0;
  double t = 0.0;
  double min_x, max_x;

  Rig(const TravelStationsParams& p, double x0) : stations(p, x0), x(x0), min_x(x0), max_x(x0) {
    joystick.Step(Handle(0.0), -kDt);  // dead-man pressed with the handle centred, before t = 0
  }

  // Runs until `until`, with the operator's action from `op`.
  void Run(double until, const Operator& op) {
    while (t < until - 0.5 * kDt) {
      const JoystickOutputs j = joystick.Step(Handle(op.ratio), t);
      const TravelStationsOutputs s =
          stations.Step({x, j.speed_request, v, j.at_middle, op.override_button}, t);
      v = s.speed_request;
      x += v * kDt;
      t += kDt;
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
    }
  }
  std::vector<std::string_view> Causes() const {
    std::vector<std::string_view> c;
    for (const auto& e : stations.log().entries()) c.push_back(e.cause);
    return c;
  }
};

TEST_CASE("9.5.1 upward tripping: stop at TTS, restart after a joystick reset, never pass TTL without override",
          "[supervisor][travel]") {
  TravelStationsParams p = FieldTravelStations();
  p.stop_lead_time = kDt;  // an ideal hook stops within one sample; this keeps it short of the station
  Rig rig(p, -98.0 * units::kFoot);  // 9.5.1 starts at −98 ft
  const double step = kVsl * kDt;    // the farthest the hook moves in one sample

  // Full hoist: TTS is 1 ft up, reached after 0.5 s at 2 ft/s.
  rig.Run(1.0, {.ratio = -1.0});
  CHECK(rig.stations.state() == TravelState::kAtTopStop);
  CHECK(rig.min_x >= p.tts);              // never beyond TTS
  CHECK(rig.x <= p.tts + 2.0 * step);     // and stopped at it
  CHECK(rig.v == 0.0);
  const double parked = rig.x;
  // Still forcing the handle does not move it (9.5.1: stops at 0.8 s, moves at 1.5 s after a reset).
  rig.Run(1.5, {.ratio = -1.0});
  CHECK(rig.x == parked);

  // Reset (back to the middle), then hoist again: it passes TTS and stops at TTL.
  rig.Run(1.6, {.ratio = 0.0});
  CHECK(rig.stations.state() == TravelState::kPastTopStop);
  rig.Run(2.5, {.ratio = -1.0});
  CHECK(rig.stations.state() == TravelState::kAtTopLimit);
  CHECK(rig.min_x >= p.ttl);
  CHECK(rig.x <= p.ttl + 2.0 * step);
  const double at_limit = rig.x;

  // TTL "does not pass even if it is forced by the joystick": neither forcing nor a reset and a new push.
  rig.Run(3.0, {.ratio = -1.0});
  rig.Run(3.1, {.ratio = 0.0});
  rig.Run(3.6, {.ratio = -1.0});
  CHECK(rig.x == at_limit);
  CHECK(rig.min_x >= p.ttl);

  // "By pushing and holding the over-ride button, we can pass the TTL station."
  rig.Run(3.7, {.ratio = -0.1, .override_button = true});
  CHECK(rig.stations.state() == TravelState::kTopOverride);
  CHECK(rig.x < p.ttl);
  // Releasing the button blocks upward motion again at once.
  rig.Run(3.8, {.ratio = -0.1});
  const double overridden = rig.x;
  CHECK(rig.stations.state() == TravelState::kAtTopLimit);
  rig.Run(4.0, {.ratio = -0.1});
  CHECK(rig.x == overridden);

  // The opposite direction is always free: lowering leaves TTL, then TTS, back between the stops.
  rig.Run(4.05, {.ratio = 0.0});
  rig.Run(5.0, {.ratio = 1.0});
  CHECK(rig.stations.state() == TravelState::kBetweenStops);
  CHECK(rig.x > p.tts);

  // Every transition with its cause, in order.
  const std::vector<std::string_view> expected = {"reached TTS",      "joystick reset at TTS",
                                                  "reached TTL",      "override pressed at TTL",
                                                  "override released", "left TTL downward",
                                                  "left TTS downward"};
  CHECK(rig.Causes() == expected);
  const auto& e = rig.stations.log().entries();
  CHECK(e.front().from == TravelState::kBetweenStops);
  CHECK(e.front().to == TravelState::kAtTopStop);
  CHECK(e.front().time == Approx(0.5).margin(0.01));  // 1 ft at 2 ft/s
  CHECK(ToString(e.front().to) == "at_TTS");
}

TEST_CASE("9.5.2 downward tripping (prototype stations): stop at DTS, reset, stop at DTL", "[supervisor][travel]") {
  TravelStationsParams p = PrototypeTravelStations();
  p.stop_lead_time = kDt;
  Rig rig(p, -2.0 * units::kFoot);
  rig.Run(1.0, {.ratio = 1.0});
  CHECK(rig.stations.state() == TravelState::kAtBottomStop);
  CHECK(rig.max_x <= p.dts);
  CHECK(rig.x >= p.dts - 2.0 * kVsl * kDt);
  rig.Run(1.5, {.ratio = 1.0});
  CHECK(rig.stations.state() == TravelState::kAtBottomStop);
  rig.Run(1.6, {.ratio = 0.0});
  rig.Run(2.5, {.ratio = 1.0});
  CHECK(rig.stations.state() == TravelState::kAtBottomLimit);
  CHECK(rig.max_x <= p.dtl);
  rig.Run(3.0, {.ratio = 1.0});
  CHECK(rig.max_x <= p.dtl);
  rig.Run(3.2, {.ratio = 1.0, .override_button = true});
  CHECK(rig.x > p.dtl);
  CHECK(rig.Causes().back() == "override pressed at DTL");
}

TEST_CASE("10.2.2 stations: the stop begins where deceleration must begin (stop_lead_time)", "[supervisor][travel]") {
  TravelStationsParams p = FieldTravelStations();
  // (5.72) with ωn = 100 (9.5), α = 0: Di = 2·VSL/ωn, so the request is cut 2/ωn seconds of travel early.
  p.stop_lead_time = 2.0 / 100.0;
  TravelStations ts(p, -98.0 * units::kFoot);
  const double di = kVsl * p.stop_lead_time;
  CHECK(ts.Step({p.tts + di + 1e-4, -kVsl, -kVsl, false, false}, 0.0).speed_request == -kVsl);
  const TravelStationsOutputs o = ts.Step({p.tts + di - 1e-4, -kVsl, -kVsl, false, false}, 0.001);
  CHECK(o.state == TravelState::kAtTopStop);
  CHECK(o.speed_request == 0.0);
  CHECK(o.blocked);
  // A hook that coasts towards the station with its request already zero is caught as well.
  TravelStations coast(p, -98.0 * units::kFoot);
  CHECK(coast.Step({p.tts + 0.5 * di, 0.0, -kVsl, false, false}, 0.0).state == TravelState::kAtTopStop);
}

TEST_CASE("10.2.2 stations: a reset seen before the stop does not release it", "[supervisor][travel]") {
  TravelStationsParams p = FieldTravelStations();
  TravelStations ts(p, p.tts + 0.01);
  // Arrives with the joystick centred (coasting): the stop is entered this sample, the reset only
  // counts from the next one, so a new push is needed after it.
  CHECK(ts.Step({p.tts, 0.0, -0.1, true, false}, 0.0).state == TravelState::kAtTopStop);
  CHECK(ts.Step({p.tts, 0.0, 0.0, true, false}, 0.001).state == TravelState::kPastTopStop);
}

TEST_CASE("10.2.2 stations: initial placement and parameter checks", "[supervisor][travel]") {
  const TravelStationsParams f = FieldTravelStations();
  CHECK(f.ttl == Approx(-99.5 * 0.3048));
  CHECK(f.dtl == Approx(-0.5 * 0.3048));
  const TravelStationsParams proto = PrototypeTravelStations();
  CHECK(proto.ttl == Approx(-7.0 * 0.3048));
  CHECK(proto.tts == Approx(-6.0 * 0.3048));
  CHECK(proto.dts == Approx(-1.0 * 0.3048));
  CHECK(proto.dtl == Approx(-0.2 * 0.3048));
  CHECK(TravelStations(f, -50.0 * units::kFoot).state() == TravelState::kBetweenStops);
  CHECK(TravelStations(f, -99.2 * units::kFoot).state() == TravelState::kPastTopStop);
  CHECK(TravelStations(f, -100.0 * units::kFoot).state() == TravelState::kAtTopLimit);
  CHECK(TravelStations(f, -0.7 * units::kFoot).state() == TravelState::kPastBottomStop);
  CHECK(TravelStations(f, 0.0).state() == TravelState::kAtBottomLimit);
  // At the limit from the start: up is blocked, down is not.
  TravelStations at_limit(f, -100.0 * units::kFoot);
  CHECK(at_limit.Step({-100.0 * units::kFoot, -0.3, 0.0, true, false}, 0.0).speed_request == 0.0);
  CHECK(at_limit.Step({-100.0 * units::kFoot, 0.3, 0.0, false, false}, 0.001).speed_request == 0.3);

  TravelStationsParams bad = f;
  std::swap(bad.tts, bad.ttl);
  CHECK_THROWS_AS(TravelStations(bad, -50.0), InputError);
  bad = f;
  bad.hysteresis = 0.0;
  CHECK_THROWS_AS(TravelStations(bad, -50.0), InputError);
}

}  // namespace
}  // namespace derrick::supervisor
