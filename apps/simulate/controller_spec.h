#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/job_table.h"
#include "job/rig_spec.h"
#include "derrick/lti/transfer_function.h"
#include "simulate/loop_controller.h"

namespace derrick::app {

/// Which loop a controller closes: the hook speed through the drawworks (negative plant gain) or
/// the top-drive speed (positive).
enum class LoopKind { kVertical, kRotational };

/// One controller of a job, as read from [controller.drawworks], [controller.top_drive] or a
/// [[compare.*]] entry. Its keys are read and checked when the job is read, so a typo fails before
/// anything runs; MakeLoopController builds the controller for a case.
struct ControllerSpec {
  std::string type = "none";  ///< none | pi | cpid | adrc | lsc | fel1 | fel2 | smc | soft_torque
  std::string label;          ///< legend and table label (default: the type, upper case)
  std::string preset;         ///< named gains of parameters.md, see ControllerHelp()
  double torque_max = 0;      ///< N.m; 0 = the rig's actuator limit
  bool feedforward = true;    ///< drawworks: add the static holding torque of (3.19)
  LoopKind kind = LoopKind::kVertical;
  std::map<std::string, double> numbers;        ///< gain overrides and options given in the job
  std::map<std::string, std::string> strings;   ///< anti_windup, plant, ...
};

/// What a controller needs to know about the loop it closes.
struct LoopContext {
  LoopKind kind;
  double sample_time;  ///< s
  double torque_max;   ///< N.m, the resolved limit
  const RigSpec* rig;
  int sections = 2;    ///< of the plant the case runs (string design quantities)
};

ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind kind);
/// Throws InputError if the controller cannot be built (e.g. an unstable design).
AnyLoopController MakeLoopController(const ControllerSpec& spec, const LoopContext& context);
/// What the design of a controller says about its loop, for summary.json: for LSC the gain and
/// phase margins and crossovers of the continuous loop K·G and of the sampled loop (5.1.3); null
/// for controllers without a linear design model.
nlohmann::json DesignReport(const ControllerSpec& spec, const LoopContext& context);
/// The numeric keys of a controller type that `derrick tune` may tune (its gains; not its orders,
/// network size or seeds).
std::vector<std::string> TunableKeys(const std::string& type);
std::string ControllerHelp();
/// The continuous transfer function of model `model` in a models.json written by `derrick
/// identify` (the design plant of plant = "file"). Throws InputError naming the file and the model.
lti::TransferFunction ContinuousModelFromFile(const std::string& path, const std::string& model);

}  // namespace derrick::app
