#pragma once

#include <string>
#include <vector>

#include "job/job_table.h"
#include "job/rig_spec.h"
#include "simulate/loop_controller.h"

namespace derrick::app {

/// Which loop a controller closes: the hook speed through the drawworks (negative plant gain) or
/// the top-drive speed (positive).
enum class LoopKind { kVertical, kRotational };

/// One controller of a job, as read from [controller.drawworks], [controller.top_drive] or a
/// [[compare.*]] entry. Its type-specific gains are read and checked when the job is read, so a
/// typo fails before anything runs; MakeLoopController builds it for a case.
struct ControllerSpec {
  std::string type = "none";  ///< none | pi (more types: see ControllerHelp())
  std::string label;          ///< legend and table label (default: the type, upper case)
  double torque_max = 0;      ///< N.m; 0 = the rig's actuator limit
  bool feedforward = true;    ///< drawworks: add the static holding torque of (3.19)
  std::vector<double> gains;  ///< in the order of the type's keys (GainKeys(type))
  std::vector<std::string> gain_keys;
};

/// What a controller needs to know about the loop it closes.
struct LoopContext {
  LoopKind kind;
  double sample_time;  ///< s
  double torque_max;   ///< N.m, the resolved limit
  const RigSpec* rig;
};

ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind kind);
AnyLoopController MakeLoopController(const ControllerSpec& spec, const LoopContext& context);
std::string ControllerHelp();

}  // namespace derrick::app
