#pragma once

// derrick's own rig plants as grey-box models: any of the rig's parameters (model::RigParamTable's
// keys: the hook mass m_top, the mud friction, the top-drive inertia, the pipe's shear modulus, the
// bit's friction coefficients, the actuators' wn, …) free, the rest at the rig's values. Each plant
// is built from BasicRigParams<T>, so the Jets differentiate the simulation with respect to each
// free key, through the string coefficients (3.39)–(3.42) as well.
//
//   hoist      the drawworks, drum, cable and hook, (3.1)–(3.19); model::HoistPlant
//              inputs  motor_command (N·m), wob (N), disturbance (N, positive down)
//              outputs hook_position (m), hook_speed (m/s), motor_torque (N·m, the actuator's (3.1))
//   torsional  the top drive (3.1), the n-element string (3.43) and the bit (3.55)–(3.62), the hook
//              speed prescribed (the stick-slip model of 3.9.3 and 9.1.2); model::TorsionalPlant
//              inputs  motor_command (N·m), hook_speed (m/s), rock_stiffness (Pa), disturbance (N·m)
//              outputs top_drive_speed, bit_speed (rad/s), motor_torque, bit_torque (N·m), wob (N),
//                      depth_of_cut (m)
//   drilling   both, joined at the bit (3.5, (3.33)–(3.36)); model::DrillingPlant
//              inputs  drawworks_command, top_drive_command (N·m), rock_stiffness (Pa),
//                      vertical_disturbance (N), rotational_disturbance (N·m)
//              outputs hook_position (m), hook_speed (m/s), drawworks_torque (N·m),
//                      top_drive_speed, bit_speed (rad/s), top_drive_torque, bit_torque (N·m),
//                      wob (N), depth_of_cut (m)
// States are the plant's, by its StateName. The bit is on bottom throughout.

#include <memory>
#include <string>
#include <vector>

#include "derrick/identification/greybox_model.h"
#include "derrick/model/rig_params.h"

namespace derrick::identification {

enum class RigPlantKind { kHoist, kTorsional, kDrilling };

/// "hoist", "torsional", "drilling"; InputError for another name.
RigPlantKind ParseRigPlantKind(const std::string& name);
std::string ToString(RigPlantKind kind);

struct RigPlantOptions {
  double pipes = 0;              ///< pipes in the string (and on the hook)
  int elements = 1;              ///< string elements n (torsional, drilling)
  bool ideal_actuators = false;  ///< the motor torques are the commands (no (3.1) dynamics)
};

/// `keys` are the free (or job-set) rig parameters, in the model's parameter order. Throws
/// InputError for a key RigParamTable() does not have, one named twice, or elements outside 1 ... 100.
std::unique_ptr<GreyBoxModel> MakeRigPlantGreyBoxModel(RigPlantKind kind, const model::RigParams& rig,
                                                       const RigPlantOptions& options,
                                                       const std::vector<std::string>& keys);

/// The hoist, as MakeRigPlantGreyBoxModel(kHoist, ...).
std::unique_ptr<GreyBoxModel> MakeHoistGreyBoxModel(const model::RigParams& rig, double pipes, bool ideal_actuator,
                                                    const std::vector<std::string>& keys);

}  // namespace derrick::identification
