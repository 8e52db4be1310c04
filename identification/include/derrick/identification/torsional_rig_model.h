#pragma once

// The torsional string of a rig as a grey-box model, driven at the top by a measured speed (the
// boundary condition of a laboratory rig or of a top drive whose speed is logged), with the bit's
// friction chosen from a family of laws. One degree of freedom, the thesis's string (3.46)–(3.54)
// reduced to the bit lump on a spring:
//
//   θ̇  = ω_top − ω_b                                  θ = φ_top − φ_b, the twist, rad
//   J·ω̇_b = T_e − T_b,   T_e = k·θ + c·(ω_top − ω_b)   the torque the string applies (3.58)
//   T_b = c_b·ω_b + T_f                                 (3.56)
//
// and the dry friction T_f by the switch (Karnopp) model (3.57) with the stick band D_w: inside the
// band the bit sticks while |T_e − c_b·ω_b| ≤ T_s (then T_b = T_e, ω̇_b = 0), and otherwise the
// friction is T_s·sign; outside it T_f = T_d(|ω_b|)·sign(ω_b), the law's sliding level:
//
//   karnopp          T_d = T_c + (T_s − T_c)·exp(−γ·|ω|)      the thesis's (3.59)–(3.61)
//   coulomb          T_d = T_c                                 Karnopp's stick with plain Coulomb sliding
//   coulomb_viscous  T_d = T_c, T_s = T_c                      no static excess
//   stribeck         T_d = T_c + (T_s − T_c)·exp(−(|ω|/v_s)²)  the classic Stribeck curve
//
// The static level is parameterised as the Coulomb level plus its excess, T_s = T_c + static_excess,
// so that the physical constraints (levels ≥ 0, dynamic ≤ static, viscous ≥ 0) are bounds. With
// scaling "constant" the levels are torques (coulomb, static_excess, N·m); with "wob" they are
// proportional to the measured weight on bit W, as μ·R_b·W in (3.59)–(3.60): coulomb_per_wob and
// static_excess_per_wob are μ_c·R_b and (μ_s − μ_c)·R_b, in m (the bit radius need not be known). Inputs: top_speed (rad/s), wob (N). Outputs: bit_speed (rad/s), bit_torque
// (T_b, N·m: what a torque-on-bit sensor measures).

#include <memory>
#include <string>

#include "derrick/identification/greybox_model.h"

namespace derrick::identification {

enum class BitLaw { kKarnopp, kCoulomb, kCoulombViscous, kStribeck };
enum class BitLawScaling { kConstant, kWob };
/// kSwitch: Karnopp's stick band (3.57), as the thesis simulates it. kSmooth: no stick phase, the
/// sliding level times tanh(ω_b/ε) with ε the stick_band parameter (a regularised law: its
/// simulation is differentiable everywhere, which the switch's is not at its event times; it is
/// stiff, ω-wise slope T_s/ε, and needs a small enough step).
enum class StickModel { kSwitch, kSmooth };

/// "karnopp", "coulomb", "coulomb_viscous", "stribeck"; throws InputError for another name.
BitLaw ParseBitLaw(const std::string& name);
std::string ToString(BitLaw law);

/// The model with the given law and scaling of its levels.
/// `elements` > 1 cuts the string into that many equal sections in series (each n·k, n·c), with
/// the parameter string_inertia lumped equally on the n − 1 inner nodes: the states are then
/// twist1 … twistN, speed1 … speed(N−1), bit_speed (for one element: twist, bit_speed).
std::unique_ptr<GreyBoxModel> MakeTorsionalRigModel(BitLaw law, BitLawScaling scaling,
                                                     StickModel stick = StickModel::kSwitch, int elements = 1);

}  // namespace derrick::identification
