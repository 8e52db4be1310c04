#pragma once

// derrick's own hoist (the thesis's drawworks, drum, cable and hook, (3.1)–(3.19); model::HoistPlant)
// as a grey-box model: any of the rig's parameters (model::RigParamTable's keys: the hook mass
// m_top, the mud friction, the sheave efficiency, the actuator's wn, …) free, the rest at the
// rig's values. The plant is built from BasicRigParams<T>, so the Jets differentiate the
// simulation with respect to each free key.
//
// Inputs: motor_command (N·m), wob (N), disturbance (N). States: the plant's, drawworks_torque,
// drawworks_torque_rate, hook_position, hook_speed. Outputs: hook_position (m), hook_speed (m/s),
// motor_torque (N·m, the actuator's output).

#include <memory>
#include <string>
#include <vector>

#include "derrick/identification/greybox_model.h"
#include "derrick/model/rig_params.h"

namespace derrick::identification {

/// `keys` are the free (or job-set) rig parameters, in the model's parameter order. Throws
/// InputError for a key RigParamTable() does not have, or one named twice.
std::unique_ptr<GreyBoxModel> MakeHoistGreyBoxModel(const model::RigParams& rig, double pipes, bool ideal_actuator,
                                                    const std::vector<std::string>& keys);

}  // namespace derrick::identification
