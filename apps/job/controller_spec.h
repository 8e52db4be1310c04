#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/job_table.h"
#include "job/rig_spec.h"
#include "derrick/lti/transfer_function.h"
#include "derrick/loop/controller_config.h"

namespace derrick::app {

// The controller's data lives in the library (lib/loop), which builds it; this layer reads it from
// the job file and checks every key when the job is read, so a typo fails before anything runs.
using loop::ControllerConfig;
using loop::LoopContext;
using loop::LoopKind;
using ControllerSpec = loop::ControllerConfig;

/// Reads one controller table. With `scheduled_on` (simulate), a [<table>.schedule] of gains per
/// pipe count (what a scheduled tune writes) is resolved at that rig's pipe count.
ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind kind, const RigSpec* scheduled_on = nullptr);
/// The rules of a controller's values beyond their TOML types: a known type, preset and keys for
/// it, finite numbers, the ESO order and the network size in range. `fail(key, message)` must not
/// return. ReadControllerSpec applies them at the table's keys; the Python module to its arguments.
void CheckControllerValues(const ControllerSpec& spec,
                           const std::function<void(const std::string& key, const std::string& message)>& fail);
/// What the design of a controller says about its loop, for summary.json: for LSC the gain and
/// phase margins and crossovers of the continuous loop K·G and of the sampled loop (5.1.3); null
/// for controllers without a linear design model.
nlohmann::json DesignReport(const ControllerSpec& spec, const LoopContext& context);
/// The numeric keys of a controller type that `derrick tune` may tune (its gains; not its orders,
/// network size or seeds).
std::vector<std::string> TunableKeys(const std::string& type);
std::string ControllerHelp();
/// The continuous transfer function of model `model` in a models.json written by `derrick
/// identify` (the design plant of plant = "file"), held to the checks of an identified plant of
/// the loop `kind` (ReadSpeedModel). Throws InputError naming the file and the model.
lti::TransferFunction ContinuousModelFromFile(const std::string& path, const std::string& model, LoopKind kind);

}  // namespace derrick::app
