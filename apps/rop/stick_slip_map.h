#pragma once

#include <string>
#include <vector>

namespace derrick::app {

/// The stick-slip "safe region" of the Soft-Torque literature ([62] in the thesis), computed with
/// derrick's torsional model: for each hook speed (which, with the rock stiffness, sets the WOB of
/// (3.33)), the lowest top-drive speed reference at which the bit no longer sticks, found by
/// bisection on closed-loop simulations (the 9.1.2 scenario: PI top drive, Karnopp bit friction).
/// The map's WOB is the mean simulated WOB at that speed, so the map is on the scale of the
/// torsional model's parameters, whatever the ROP model's scale is.
struct StickSlipMapSpec {
  std::string rig_preset = "field";
  double pipes = 100;
  std::string convention = "physical";
  double rock_stiffness = 150.0;            ///< Pa
  std::vector<double> hook_speeds;          ///< m/s, one map point each
  double min_speed = 0.5, max_speed = 23.0;  ///< rad/s, the bisection's bracket
  double duration = 20.0, dt = 1e-4;        ///< s
  double kp = 2e4, ki = 2e5;                ///< the top-drive PI, N·m per rad/s and per rad
  int bisections = 8;
};

struct StickSlipMap {
  std::vector<double> wob;         ///< N, increasing
  std::vector<double> min_speed;   ///< rad/s
  std::vector<double> hook_speed;  ///< m/s, the spec's hook speed of each point
  std::vector<std::string> notes;  ///< points where the bracket did not contain the boundary
  int simulations = 0;
};

/// Throws InputError for a bad spec (no hook speed, a bracket that is not increasing, …).
StickSlipMap ComputeStickSlipMap(const StickSlipMapSpec& spec);

/// The map's probe: whether the bit sticks in the analysis window (the second half of the run) at
/// top-drive speed reference `speed` (rad/s) and hook speed `hook_speed` (m/s).
bool SticksAt(const StickSlipMapSpec& spec, double speed, double hook_speed);

}  // namespace derrick::app
