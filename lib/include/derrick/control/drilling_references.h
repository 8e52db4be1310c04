#pragma once

namespace derrick::control {

/// The references of the two speed loops while drilling, as the WOB limiters (5.73)–(5.75) and the
/// autonomous driller (ch. 8) produce them.
template <typename T>
struct DrillingReferences {
  T hook_speed;    ///< v or ROP, m/s, positive down
  T rotary_speed;  ///< ω, rad/s
};

}  // namespace derrick::control
