#pragma once

// Whether a simulated run stayed inside the rig's physical envelope (issue 13, item 14): a negated
// top-drive gain ran the top drive to −58.8 rad/s against a 0.63 rad/s reference with its torque
// pinned at the limit, and a negated hoist gain flew the hook 8 m up at 34 m/s, both with exit 0
// and no word. Such a run still completes (it is what the job asked for), but says so: a warning
// on stderr, in summary.json ("envelope_warnings") and in report.md.

#include <limits>
#include <string>
#include <vector>

#include "derrick/model/rig_params.h"
#include "derrick/sim/signal_log.h"

namespace derrick::loop {

/// A speed counts as beyond its maximum above this factor of it: drives trip on overspeed at 110 to
/// 120 % of their rating, and a well-tuned step overshoots its set-point by a few per cent.
constexpr double kOverspeedFactor = 1.1;
/// A tuning step is rejected above this factor of the maximum speed: a run-away the rig cannot
/// follow, not an overshoot past the rating (the Table 10.2 step overshoots VSLmax by 12 %, which
/// its requirements, not the envelope, judge).
constexpr double kRunawayFactor = 2.0;

/// What left the envelope in `log`, one sentence each, prefixed by `label` (the case): the hook or
/// the top drive beyond its maximum speed, the hook above the top travel limit, a motor command at
/// its torque limit for more than half of the run. Speeds count beyond kOverspeedFactor × maximum.
/// `commands_until` (s): the commands are judged on the rows before it only: after an emergency
/// stop that takes the torque away (6.4: Cat 2 brake only, Cat 0) the drive's torque is zero
/// whatever the loop commands, and a loop winding up against it has not lost control of anything.
std::vector<std::string> EnvelopeWarnings(const sim::SignalLog& log, const model::RigParams& rig, const std::string& label,
                                          double commands_until = std::numeric_limits<double>::infinity());

}  // namespace derrick::loop
