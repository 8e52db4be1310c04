#pragma once

#include <map>
#include <optional>
#include <string>

#include "derrick/loop/loop_controller.h"
#include "derrick/lti/transfer_function.h"
#include "derrick/model/rig_config.h"

namespace derrick::loop {

/// Which loop a controller closes: the hook speed through the drawworks (negative plant gain) or
/// the top-drive speed (positive).
enum class LoopKind { kVertical, kRotational };

/// One speed-loop controller as plain data: its type, its named gains and options, and what its
/// design needs. The job files' [controller.*] tables are read into this by apps/job; the library
/// builds the controller from it (controller_factory.h).
struct ControllerConfig {
  std::string type = "none";  ///< none | pi | cpid | adrc | lsc | fel1 | fel2 | smc | soft_torque
  std::string label;          ///< legend and table label (default: the type, upper case)
  std::string preset;         ///< named gains of parameters.md (apps/job/controller_spec.h lists them)
  double torque_max = 0;      ///< N.m; 0 = the rig's actuator limit
  bool feedforward = true;    ///< drawworks: add the static holding torque of (3.19)
  LoopKind kind = LoopKind::kVertical;
  std::map<std::string, double> numbers;        ///< gain overrides and options
  std::map<std::string, std::string> strings;   ///< anti_windup, plant, ...
  /// LSC with plant = "file": the continuous design plant, already read (from an identified model).
  std::optional<lti::TransferFunction> design_plant;
};

/// What a controller needs to know about the loop it closes.
struct LoopContext {
  LoopKind kind;
  double sample_time;  ///< s
  double torque_max;   ///< N.m, the resolved limit
  const model::RigConfig* rig;
  int sections = 2;    ///< of the plant the case runs (string design quantities)
};

/// The double controller of `config` for the loop `context` (simulation); the scalar-generic
/// builder is controller_factory.h. An empty controller for type "none"; throws InputError if it
/// cannot be built (e.g. an unstable design).
AnyLoopController MakeLoopController(const ControllerConfig& config, const LoopContext& context);

}  // namespace derrick::loop
