#pragma once

#include <limits>
#include <string_view>

#include "derrick/supervisor/transition_log.h"

namespace derrick::supervisor {

/// States of the travel-station chart, thesis 6.2, 10.2.2 (Fig. 10.13), 5.3 and 9.5.1–9.5.2.
/// "Top" is up (more negative position), "bottom" is down.
enum class TravelState : int {
  kBetweenStops = 0,  ///< between TTS and DTS: the request passes unchanged
  kAtTopStop = 1,     ///< reached TTS going up: upward motion blocked until a joystick reset
  kPastTopStop = 2,   ///< released after a reset, between TTS and TTL: upward motion allowed
  kAtTopLimit = 3,    ///< reached TTL: upward motion blocked, even when forced; only override passes
  kTopOverride = 4,   ///< override held at or beyond TTL: upward motion allowed
  kAtBottomStop = 5,  ///< reached DTS going down: downward motion blocked until a joystick reset
  kPastBottomStop = 6,
  kAtBottomLimit = 7,
  kBottomOverride = 8,
};

std::string_view ToString(TravelState s);

/// Positions of the four travel stations, m, positive down like every hook position in derrick, so
/// the order is TTL < TTS < DTS < DTL (the thesis's "more negative is higher").
struct TravelStationsParams {
  double ttl;  ///< top travel limit
  double tts;  ///< top travel stop
  double dts;  ///< down travel stop
  double dtl;  ///< down travel limit
  /// The request is cut when the hook is within |v|·stop_lead_time of a station, v being the
  /// faster of the request and the measured speed towards it. This is "the point at which the hook
  /// starts to decelerate" of 10.2.2. With the shaped deceleration (5.70)–(5.72) (ξ = 1) the
  /// braking distance is Di = c·VSL/ωn, c from Table 5.1 (1.9989 for α = 0.001, 2 for α = 0), so
  /// use c/ωn plus one supervisor sample. For a hook that follows the request at once (a kinematic
  /// test), one sample is enough to stop before the station instead of one sample past it.
  double stop_lead_time = 0.0;
  /// A station is left (its blocking cleared) only once the hook has moved this far back from
  /// where it stopped, m, so measurement noise at a station cannot toggle the state.
  double hysteresis = 0.005;
  /// Speed bound while the override button carries the hook past a limit, m/s. The thesis sets
  /// none ("by pushing and holding the over-ride button, we can pass the TTL station").
  double override_max_speed = std::numeric_limits<double>::infinity();

  /// Throws InputError unless TTL < TTS < DTS < DTL, all finite, and the other values are sane.
  void Validate() const;
};

/// Field rig stations (parameters.md): TTL −99.5, TTS −99, DTS −1, DTL −0.5 ft, in metres.
TravelStationsParams FieldTravelStations();
/// Prototype stations (parameters.md): TTL −7, TTS −6, DTS −1, DTL −0.2 ft, in metres.
TravelStationsParams PrototypeTravelStations();

struct TravelStationsInputs {
  double position = 0.0;       ///< hook position x, m, positive down
  double speed_request = 0.0;  ///< requested hook speed, m/s, positive down (the joystick's)
  double hook_speed = 0.0;     ///< measured hook speed, m/s, positive down
  bool joystick_reset = false; ///< joystick centred (JoystickOutputs::at_middle)
  bool override_button = false;  ///< override pushed and held
};

struct TravelStationsOutputs {
  TravelState state = TravelState::kBetweenStops;
  /// The request after the stations: motion towards a blocking station is zeroed; motion away
  /// from it always passes. Feed it to the speed-profile shaper, whose deceleration (5.70) then
  /// brings the hook to rest at the station.
  double speed_request = 0.0;
  bool blocked = false;  ///< the request was reduced this sample
};

/// The travel-station logic of 10.2.2, as 9.5.1 and 9.5.2 exercise it.
///
/// Going up from between the stops, the request is cut when the hook reaches TTS (less the lead
/// distance), and the hook stops there. It moves up again only after the joystick is reset (returned
/// to the middle) and pushed again. It then stops at TTL and does not move up again, even if the
/// joystick is forced; it moves only in the opposite direction. Holding the override button
/// lets it pass TTL; releasing the button blocks upward motion again. The bottom (DTS, DTL, lowering)
/// mirrors this. Motion away from a station is never blocked.
///
///   TravelStations ts(FieldTravelStations(), x0);
///   const TravelStationsOutputs o = ts.Step({x, joystick.speed_request, v, joystick.at_middle, override}, t);
///
/// Warning: the stations only gate a speed request. A position controller or a shaper that keeps
/// moving after its request is zeroed must take its own braking distance into stop_lead_time,
/// or the hook stops past the station.
class TravelStations final {
 public:
  /// `initial_position` places the hook: past TTS (between TTS and TTL) starts released, at or past
  /// TTL starts at the limit, likewise at the bottom. Throws InputError on bad parameters.
  TravelStations(const TravelStationsParams& p, double initial_position,
                 std::size_t log_capacity = TransitionLog<TravelState>::kDefaultCapacity);

  TravelStationsOutputs Step(const TravelStationsInputs& in, double t);

  /// Re-places the hook (as the constructor) and clears the log.
  void Reset(double position);

  TravelState state() const { return state_; }
  const TransitionLog<TravelState>& log() const { return log_; }
  const TravelStationsParams& params() const { return p_; }

 private:
  void Enter(TravelState to, double t, std::string_view cause);

  TravelStationsParams p_;
  TravelState state_ = TravelState::kBetweenStops;
  TransitionLog<TravelState> log_;
  // Where the hook must get back to (down for the top stations, up for the bottom ones) before a
  // blocking state is left; set on entry from the position at which the hook stopped.
  double release_position_ = 0.0;
};

}  // namespace derrick::supervisor
