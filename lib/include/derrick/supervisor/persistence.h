#pragma once

// A condition that counts only once it has held for a while (the charts' checks with a delay: the
// torque transfer, the speed following, the frozen-sensor cross-checks).

namespace derrick::supervisor {

/// Sample times are sums of a sample period, so a delay of n periods may come out a rounding error
/// short; this much slack keeps such a delay at n samples.
inline constexpr double kTimeSlack = 1e-9;

/// True once `raw` has held continuously for `delay` seconds; `holding` and `since` are the
/// caller's state for this condition.
inline bool Persists(bool raw, double t, double delay, bool& holding, double& since) {
  if (!raw) {
    holding = false;
    return false;
  }
  if (!holding) {
    holding = true;
    since = t;
  }
  return t - since >= delay - kTimeSlack;
}

}  // namespace derrick::supervisor
