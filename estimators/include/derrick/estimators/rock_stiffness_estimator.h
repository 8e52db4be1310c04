#pragma once

namespace derrick::estimators {

/// The rock-stiffness estimator (7.13)–(7.14) and the torque-on-bit estimate (7.15) of 7.2.2.
///
/// The cutting torque is T = ½·Rb²·d·ε with depth of cut d = 2π·v/ωb (3.25); the surface knows the
/// weight on bit W, and the drag-bit model gives the torque it implies, T = Rb·W/(2ξ). Gradient
/// descent on ½e², e = T − ½·Rb²·d·ε̂ (7.12), gives (7.13),
///
///   dε̂/dt = γ·(T − ½·Rb²·d·ε̂)·½·Rb²·d,   d = 2π·v/ω̂b   (= (7.14) written out),
///
/// and the torque-on-bit estimate T̂ = ½·Rb²·d·ε̂ = π·Rb²·v·ε̂/ω̂b (7.15), with the observer's
/// bit speed ω̂b. Over one step d is held, so the update is the exact solution of that linear ODE
/// (ε̂ relaxes to T/(½Rb²d) with rate γ·(½Rb²d)²): unconditionally stable for any γ and step.
/// While |ω̂b| is below min_bit_speed (the bit sticks, or the estimate says so), d = 2πv/ω̂b is not
/// defined and ε̂ is held; T̂ is then reported as the measured T (no cutting model applies).
struct RockStiffnessParams {
  double gamma = 5e7;          ///< γ, the thesis's 9.3 value
  double bit_radius = 0.1;     ///< Rb, m
  double xi = 1.0;             ///< ξ of the drag bit (3.25)
  double min_bit_speed = 0.1;  ///< rad/s
};

class RockStiffnessEstimator final {
 public:
  /// Throws InputError unless γ, Rb, ξ > 0, min_bit_speed ≥ 0 and the initial estimate is finite.
  RockStiffnessEstimator(const RockStiffnessParams& params, double initial_estimate);

  /// One step of dt (s) with the measured W (N), the rate of penetration v (m/s) and ω̂b (rad/s).
  void Step(double dt, double wob, double rop, double bit_speed_estimate);

  double rock_stiffness() const { return estimate_; }  ///< ε̂, Pa
  /// (7.15) at the current ε̂, N·m.
  double TorqueOnBit(double wob, double rop, double bit_speed_estimate) const;

 private:
  RockStiffnessParams p_;
  double estimate_;
};

}  // namespace derrick::estimators
