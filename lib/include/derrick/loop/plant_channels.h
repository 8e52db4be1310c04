#pragma once

// How the simulate job drives each plant: which scenario channels it reads, where its controlled
// speeds are in the state, and how channel values become plant inputs. One traits class per plant,
// so the case runner is written once for all of them.

#include <array>
#include <string_view>

#include "derrick/model/drilling_plant.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/model/sampled_speed_plant.h"
#include "derrick/model/torsional_plant.h"

namespace derrick::loop {

/// A scenario channel: its job-file key under [scenario] and its SI unit.
struct ChannelSpec {
  std::string_view name;
  std::string_view unit;
  std::string_view meaning;
};

/// Indices of the channels every plant knows (absent ones read as 0 unless stated).
enum Channel : int {
  kRotaryReference = 0,  // rad/s, top-drive PI target
  kTopDriveTorque,       // N.m, open-loop top-drive command
  kHookSpeed,            // m/s, prescribed hook speed (torsional plant)
  kRockStiffness,        // Pa
  kRotationalDisturbance,  // N.m
  kOnBottom,             // 1 = drilling, 0 = off bottom (default 1 on the torsional and drilling plants)
  kHookSpeedReference,   // m/s, drawworks PI target
  kDrawworksTorque,      // N.m, open-loop drawworks command
  kWob,                  // N, external weight on bit (hoist plant)
  kVerticalDisturbance,  // N
  // Operator inputs of the [supervisor] chain (hoist and drilling plants), not plant inputs.
  kJoystick,             // RJS ∈ [−1, 1]
  kDeadMan,              // 1 = pressed (default)
  kOverride,             // 1 = held
  kPositionReference,    // m, TPC target
  kRopReference,         // m/s
  kRpmReference,         // rad/s
  kChannelCount
};

inline constexpr std::array<ChannelSpec, kChannelCount> kChannels = {{
    {"rotary_speed_reference", "rad/s", "top-drive speed reference for the top-drive PI"},
    {"top_drive_torque", "N.m", "open-loop top-drive torque command (when there is no top-drive controller)"},
    {"hook_speed", "m/s", "prescribed hook speed, positive down (torsional plant: sets the depth of cut)"},
    {"rock_stiffness", "Pa", "intrinsic specific energy eps of the rock (3.22)"},
    {"rotational_disturbance", "N.m", "external torque Dr on the top drive"},
    {"on_bottom", "1", "1 while the bit drills, 0 off bottom (W = T = 0); default 1"},
    {"hook_speed_reference", "m/s", "hook speed reference for the drawworks PI, positive down"},
    {"drawworks_torque", "N.m", "open-loop drawworks motor torque (when there is no drawworks controller)"},
    {"wob", "N", "external weight on bit (hoist plant)"},
    {"vertical_disturbance", "N", "external vertical force Dv, positive down"},
    {"joystick", "1", "[supervisor] joystick ratio RJS in [-1, 1] (positive lowers unless forward_hoists)"},
    {"dead_man", "1", "[supervisor] dead-man button, 1 = pressed (default 1)"},
    {"override", "1", "[supervisor] travel-limit override button, 1 = held"},
    {"position_reference", "m", "[supervisor] TPC target position, positive down"},
    {"rop_reference", "m/s", "[supervisor] rate of penetration for DVC"},
    {"rpm_reference", "rad/s", "[supervisor] top-drive speed for DVC, RVC and BRVC"},
}};

/// The operator channels a [supervisor] reads.
inline constexpr std::array<Channel, 6> kOperatorChannels = {kJoystick, kDeadMan, kOverride,
                                                             kPositionReference, kRopReference, kRpmReference};
/// The channels a [supervisor] writes, which a job must then not set in [scenario].
inline constexpr std::array<Channel, 3> kSupervisedChannels = {kHookSpeedReference, kRotaryReference, kOnBottom};

template <class Plant>
struct PlantTraits;

// The traits hold for every scalar: the loop of a tune runs them on Jets, simulate's on double. The
// measured motor torques are the actuators' outputs (3.1), as the plant's signals report them. A
// plant has the top-drive members if kHasString, the drawworks ones if kHasHoist (ClosedLoop reads
// them only under those flags).

template <typename T, int kElements>
struct PlantTraits<model::TorsionalPlant<T, kElements>> {
  using Plant = model::TorsionalPlant<T, kElements>;
  using Input = typename Plant::Input;
  using State = typename Plant::State;
  static constexpr std::string_view kName = "torsional";
  static constexpr bool kHasHoist = false, kHasString = true;
  static constexpr std::array<Channel, 6> kAccepts = {kRotaryReference, kTopDriveTorque, kHookSpeed,
                                                      kRockStiffness, kRotationalDisturbance, kOnBottom};
  static int TopDriveSpeedIndex(const Plant&) { return 3; }
  static int BitSpeedIndex(const Plant& p) { return p.num_states() - 1; }
  static int HookSpeedIndex(const Plant&) { return -1; }
  static void Apply(const double* ch, bool top_open_loop, bool, Input& u) {
    if (top_open_loop) u.motor_command = T(ch[kTopDriveTorque]);
    u.hook_speed = T(ch[kHookSpeed]);
    u.rock_stiffness = T(ch[kRockStiffness]);
    u.disturbance = T(ch[kRotationalDisturbance]);
    u.contact = ch[kOnBottom] > 0.5 ? model::BitContact::kOnBottom : model::BitContact::kOffBottom;
  }
  static T TopTorque(const Plant& p, const State& x, const Input& u) { return p.actuator().Output(x[0], u.motor_command); }
  static T& TopCommand(Input& u) { return u.motor_command; }
};

template <typename T>
struct PlantTraits<model::HoistPlant<T>> {
  using Plant = model::HoistPlant<T>;
  using Input = typename Plant::Input;
  using State = typename Plant::State;
  static constexpr std::string_view kName = "hoist";
  static constexpr bool kHasHoist = true, kHasString = false;
  static constexpr std::array<Channel, 10> kAccepts = {kHookSpeedReference, kDrawworksTorque, kWob,
                                                       kVerticalDisturbance, kJoystick, kDeadMan,
                                                       kOverride, kPositionReference, kRopReference,
                                                       kRpmReference};
  static int TopDriveSpeedIndex(const Plant&) { return -1; }
  static int BitSpeedIndex(const Plant&) { return -1; }
  static int HookSpeedIndex(const Plant&) { return 3; }
  static void Apply(const double* ch, bool, bool draw_open_loop, Input& u) {
    if (draw_open_loop) u.motor_command = T(ch[kDrawworksTorque]);
    u.wob = T(ch[kWob]);
    u.disturbance = T(ch[kVerticalDisturbance]);
  }
  static T DrawTorque(const Plant& p, const State& x, const Input& u) { return p.actuator().Output(x[0], u.motor_command); }
  static T* DrawworksCommand(Input& u) { return &u.motor_command; }
  static T& VerticalDisturbance(Input& u) { return u.disturbance; }
  static const model::HoistPlant<T>& Hoist(const Plant& p) { return p; }
  static const T& HookPosition(const State& x) { return x[2]; }
};

template <typename T, int kElements>
struct PlantTraits<model::DrillingPlant<T, kElements>> {
  using Plant = model::DrillingPlant<T, kElements>;
  using Input = typename Plant::Input;
  using State = typename Plant::State;
  static constexpr std::string_view kName = "drilling";
  static constexpr bool kHasHoist = true, kHasString = true;
  static constexpr std::array<Channel, 14> kAccepts = {
      kRotaryReference, kTopDriveTorque, kRockStiffness, kRotationalDisturbance, kOnBottom,
      kHookSpeedReference, kDrawworksTorque, kVerticalDisturbance, kJoystick, kDeadMan,
      kOverride, kPositionReference, kRopReference, kRpmReference};
  static int TopDriveSpeedIndex(const Plant&) { return 7; }
  static int BitSpeedIndex(const Plant& p) { return p.num_states() - 1; }
  static int HookSpeedIndex(const Plant&) { return 3; }
  static void Apply(const double* ch, bool top_open_loop, bool draw_open_loop, Input& u) {
    if (top_open_loop) u.top_drive_command = T(ch[kTopDriveTorque]);
    if (draw_open_loop) u.drawworks_command = T(ch[kDrawworksTorque]);
    u.rock_stiffness = T(ch[kRockStiffness]);
    u.rotational_disturbance = T(ch[kRotationalDisturbance]);
    u.vertical_disturbance = T(ch[kVerticalDisturbance]);
    u.contact = ch[kOnBottom] > 0.5 ? model::BitContact::kOnBottom : model::BitContact::kOffBottom;
  }
  static T TopTorque(const Plant& p, const State& x, const Input& u) { return p.top_drive().Output(x[4], u.top_drive_command); }
  static T& TopCommand(Input& u) { return u.top_drive_command; }
  static T DrawTorque(const Plant& p, const State& x, const Input& u) {
    return p.hoist().actuator().Output(x[0], u.drawworks_command);
  }
  static T* DrawworksCommand(Input& u) { return &u.drawworks_command; }
  static T& VerticalDisturbance(Input& u) { return u.vertical_disturbance; }
  static T& RotationalDisturbance(Input& u) { return u.rotational_disturbance; }
  static const model::HoistPlant<T>& Hoist(const Plant& p) { return p.hoist(); }
  static const T& HookPosition(const State& x) { return x[2]; }
};

// An identified model of the hoist, continuous (linear_speed_plant.h) or sampled at its own sample
// time (sampled_speed_plant.h): the drawworks loop only, its motor torque the command (the
// identified model includes the actuator), no gravity model (no Hoist()).
template <class P>
struct IdentifiedSpeedPlantTraits {
  using Plant = P;
  using T = typename Plant::Scalar;
  using Input = typename Plant::Input;
  using State = typename Plant::State;
  static constexpr std::string_view kName = "identified";
  static constexpr bool kHasHoist = true, kHasString = false;
  static constexpr std::array<Channel, 2> kAccepts = {kHookSpeedReference, kDrawworksTorque};
  static int TopDriveSpeedIndex(const Plant&) { return -1; }
  static int BitSpeedIndex(const Plant&) { return -1; }
  static int HookSpeedIndex(const Plant&) { return Plant::kHookSpeedIndex; }
  static void Apply(const double* ch, bool, bool draw_open_loop, Input& u) {
    if (draw_open_loop) u.motor_command = T(ch[kDrawworksTorque]);
  }
  static T DrawTorque(const Plant&, const State&, const Input& u) { return u.motor_command; }
  static T* DrawworksCommand(Input& u) { return &u.motor_command; }
  static const T& HookPosition(const State& x) { return Plant::HookPosition(x); }
};
template <typename T>
struct PlantTraits<model::LinearSpeedPlant<T>> : IdentifiedSpeedPlantTraits<model::LinearSpeedPlant<T>> {};
template <typename T>
struct PlantTraits<model::SampledSpeedPlant<T>> : IdentifiedSpeedPlantTraits<model::SampledSpeedPlant<T>> {};

}  // namespace derrick::loop
