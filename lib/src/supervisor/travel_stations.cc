#include "derrick/supervisor/travel_stations.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"
#include "derrick/units/units.h"

namespace derrick::supervisor {

std::string_view ToString(TravelState s) {
  switch (s) {
    case TravelState::kBetweenStops: return "between_stops";
    case TravelState::kAtTopStop: return "at_TTS";
    case TravelState::kPastTopStop: return "past_TTS";
    case TravelState::kAtTopLimit: return "at_TTL";
    case TravelState::kTopOverride: return "TTL_override";
    case TravelState::kAtBottomStop: return "at_DTS";
    case TravelState::kPastBottomStop: return "past_DTS";
    case TravelState::kAtBottomLimit: return "at_DTL";
    case TravelState::kBottomOverride: return "DTL_override";
  }
  return "unknown";
}

void TravelStationsParams::Validate() const {
  const auto str = [](double v) { return std::to_string(v); };
  if (!(std::isfinite(ttl) && std::isfinite(tts) && std::isfinite(dts) && std::isfinite(dtl))) {
    throw InputError("travel stations: TTL, TTS, DTS and DTL must be finite");
  }
  if (!(ttl < tts && tts < dts && dts < dtl)) {
    throw InputError("travel stations: expected TTL < TTS < DTS < DTL in metres, positive down (more negative is "
                     "higher), got TTL " + str(ttl) + ", TTS " + str(tts) + ", DTS " + str(dts) + ", DTL " + str(dtl));
  }
  if (!(std::isfinite(stop_lead_time) && stop_lead_time >= 0.0)) {
    throw InputError("travel stations: stop_lead_time must be finite and >= 0 s, got " + str(stop_lead_time));
  }
  if (!(std::isfinite(hysteresis) && hysteresis > 0.0)) {
    throw InputError("travel stations: hysteresis must be finite and > 0 m, got " + str(hysteresis));
  }
  if (!(override_max_speed > 0.0)) {
    throw InputError("travel stations: override_max_speed must be > 0 m/s, got " + str(override_max_speed));
  }
}

TravelStationsParams FieldTravelStations() {
  TravelStationsParams p{};
  p.ttl = -99.5 * units::kFoot;
  p.tts = -99.0 * units::kFoot;
  p.dts = -1.0 * units::kFoot;
  p.dtl = -0.5 * units::kFoot;
  return p;
}

TravelStationsParams PrototypeTravelStations() {
  TravelStationsParams p{};
  p.ttl = -7.0 * units::kFoot;
  p.tts = -6.0 * units::kFoot;
  p.dts = -1.0 * units::kFoot;
  p.dtl = -0.2 * units::kFoot;
  p.hysteresis = 0.002;  // the prototype's DTS–DTL gap is 0.24 m
  return p;
}

TravelStations::TravelStations(const TravelStationsParams& p, double initial_position, std::size_t log_capacity)
    : p_(p), log_(log_capacity) {
  p_.Validate();
  Reset(initial_position);
}

void TravelStations::Reset(double x) {
  if (!std::isfinite(x)) throw InputError("travel stations: initial position must be finite");
  log_.Clear();
  if (x <= p_.ttl) {
    state_ = TravelState::kAtTopLimit;
    release_position_ = p_.ttl + p_.hysteresis;
  } else if (x <= p_.tts) {
    state_ = TravelState::kPastTopStop;
    release_position_ = p_.tts + p_.hysteresis;
  } else if (x >= p_.dtl) {
    state_ = TravelState::kAtBottomLimit;
    release_position_ = p_.dtl - p_.hysteresis;
  } else if (x >= p_.dts) {
    state_ = TravelState::kPastBottomStop;
    release_position_ = p_.dts - p_.hysteresis;
  } else {
    state_ = TravelState::kBetweenStops;
  }
}

void TravelStations::Enter(TravelState to, double t, std::string_view cause) {
  log_.Record(t, state_, to, cause);
  state_ = to;
}

TravelStationsOutputs TravelStations::Step(const TravelStationsInputs& in, double t) {
  const double x = in.position;
  // The fastest motion towards each end, from the request or the measurement, so a hook that
  // still coasts after its request was zeroed is caught too.
  const double up = std::min({in.speed_request, in.hook_speed, 0.0});
  const double down = std::max({in.speed_request, in.hook_speed, 0.0});
  const double x_up = x + p_.stop_lead_time * up;      // where the hook will be when it has stopped
  const double x_down = x + p_.stop_lead_time * down;

  // One transition per sample, as a Stateflow chart takes one per tick; a reset must therefore be
  // seen in a later sample than the stop it releases.
  switch (state_) {
    case TravelState::kBetweenStops:
      if (x_up <= p_.tts) {
        release_position_ = std::max(p_.tts, x) + p_.hysteresis;
        Enter(TravelState::kAtTopStop, t, "reached TTS");
      } else if (x_down >= p_.dts) {
        release_position_ = std::min(p_.dts, x) - p_.hysteresis;
        Enter(TravelState::kAtBottomStop, t, "reached DTS");
      }
      break;
    case TravelState::kAtTopStop:
      if (in.joystick_reset) {
        Enter(TravelState::kPastTopStop, t, "joystick reset at TTS");
      } else if (x > release_position_) {
        Enter(TravelState::kBetweenStops, t, "left TTS downward");
      }
      break;
    case TravelState::kPastTopStop:
      if (x_up <= p_.ttl) {
        release_position_ = std::max(p_.ttl, x) + p_.hysteresis;
        Enter(TravelState::kAtTopLimit, t, "reached TTL");
      } else if (x > std::max(release_position_, p_.tts + p_.hysteresis)) {
        Enter(TravelState::kBetweenStops, t, "left TTS downward");
      }
      break;
    case TravelState::kAtTopLimit:
      if (in.override_button) {
        Enter(TravelState::kTopOverride, t, "override pressed at TTL");
      } else if (x > release_position_) {
        release_position_ = p_.tts + p_.hysteresis;
        Enter(TravelState::kPastTopStop, t, "left TTL downward");
      }
      break;
    case TravelState::kTopOverride:
      if (!in.override_button) {
        release_position_ = std::max(p_.ttl, x) + p_.hysteresis;
        Enter(TravelState::kAtTopLimit, t, "override released");
      } else if (x > release_position_) {
        release_position_ = p_.tts + p_.hysteresis;
        Enter(TravelState::kPastTopStop, t, "left TTL downward");
      }
      break;
    case TravelState::kAtBottomStop:
      if (in.joystick_reset) {
        Enter(TravelState::kPastBottomStop, t, "joystick reset at DTS");
      } else if (x < release_position_) {
        Enter(TravelState::kBetweenStops, t, "left DTS upward");
      }
      break;
    case TravelState::kPastBottomStop:
      if (x_down >= p_.dtl) {
        release_position_ = std::min(p_.dtl, x) - p_.hysteresis;
        Enter(TravelState::kAtBottomLimit, t, "reached DTL");
      } else if (x < std::min(release_position_, p_.dts - p_.hysteresis)) {
        Enter(TravelState::kBetweenStops, t, "left DTS upward");
      }
      break;
    case TravelState::kAtBottomLimit:
      if (in.override_button) {
        Enter(TravelState::kBottomOverride, t, "override pressed at DTL");
      } else if (x < release_position_) {
        release_position_ = p_.dts - p_.hysteresis;
        Enter(TravelState::kPastBottomStop, t, "left DTL upward");
      }
      break;
    case TravelState::kBottomOverride:
      if (!in.override_button) {
        release_position_ = std::min(p_.dtl, x) - p_.hysteresis;
        Enter(TravelState::kAtBottomLimit, t, "override released");
      } else if (x < release_position_) {
        release_position_ = p_.dts - p_.hysteresis;
        Enter(TravelState::kPastBottomStop, t, "left DTL upward");
      }
      break;
  }

  TravelStationsOutputs out;
  out.state = state_;
  const double v = std::isfinite(in.speed_request) ? in.speed_request : 0.0;
  switch (state_) {
    case TravelState::kAtTopStop:
    case TravelState::kAtTopLimit:
      out.speed_request = std::max(v, 0.0);
      break;
    case TravelState::kTopOverride:
      out.speed_request = std::max(v, -p_.override_max_speed);
      break;
    case TravelState::kAtBottomStop:
    case TravelState::kAtBottomLimit:
      out.speed_request = std::min(v, 0.0);
      break;
    case TravelState::kBottomOverride:
      out.speed_request = std::min(v, p_.override_max_speed);
      break;
    default:
      out.speed_request = v;
      break;
  }
  out.blocked = out.speed_request != in.speed_request;
  return out;
}

}  // namespace derrick::supervisor
