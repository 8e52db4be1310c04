#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace derrick::model {

/// Which coefficient of the torsional string is called stiffness and which damping.
///
/// The thesis (3.39) defines C = G·JP/(NP·LP) and calls it the torsional *damping*, and uses the
/// table value k = 0.473 as the *stiffness*; its ranges (5.56) follow that assignment. Physically,
/// G·JP/L is the torsional stiffness of the pipe. kThesis reproduces the thesis; kPhysical swaps the
/// two into their physical roles: K = G·JP/(NP·LP) and C = 0.473 N·m·s/rad (the table's "k").
/// Every result written by derrick says which convention it used.
enum class StringConvention { kThesis, kPhysical };

/// How the pipe inertia is split between the top drive, the intermediate sections and the BHA.
/// kEqual: (3.40)–(3.42), 1/(n+1) of the pipe to each lump (for n = 1 this is (3.51)–(3.52)).
/// kThirds: (3.53)–(3.54), 2/3 to the top drive and 1/3 to the BHA; defined only for n = 1.
enum class InertiaSplit { kEqual, kThirds };

/// Appendix A of the thesis: every constant of the field rig and of the laboratory prototype, in SI.
///
/// The two presets FieldRig() and PrototypeRig() carry the table values (parameters.md decodes them).
/// A job file overrides any of them by its key (the names below); see RigParamTable() for the list
/// of keys with their units. Derived quantities (masses, inertias, string coefficients) are
/// computed by the models from these, so an override of, e.g., rpo changes JP and C consistently.
///
/// The struct is double-only on purpose: rig constants are data. Models that are differentiated
/// (tuning, identification) take their differentiable parameters as T separately.
struct RigParams {
  // Hoisting system (3.2)–(3.20).
  double g = 9.81;          ///< gravity, m/s²
  double rg = 10;           ///< gearbox ratio RG (3.2)–(3.3)
  double lines = 6;         ///< n, number of cable lines through the sheaves
  double sheave_efficiency = 0.9615;  ///< K in (3.10), efficiency between sheave and cable
  double r1 = 0.381;        ///< R1, drum cylinder radius (bare), m
  double r2 = 0.32;         ///< R2, cylinder radius used in the drum inertia (3.8), m
  double m_disk = 200;      ///< mass of each drum disc, kg
  double r_disk = 1.2;      ///< radius of each disc, m
  double m_cable0 = 1000;   ///< mca0, cable mass at x = 0, kg
  double m_cyl0 = 500;      ///< mcyl0, drum cylinder mass at x = 0, kg
  double r_cable = 0.01;    ///< rc, cable radius, m
  double m_cable_per_m = 1; ///< mca1, cable mass per metre, kg/m
  double m_top = 50000;     ///< mT, top-drive (hook) mass, kg
  double rows = 20;         ///< i, turns of cable per layer on the drum
  double layers = 10;       ///< j, layers of cable wound on the drum at x = 0
  double hook_density = 7500;  ///< HD, density of the hook load, kg/m³
  double pipe_mass = 1000;  ///< MP, mass of one drill pipe, kg
  double mud_density = 1400;   ///< MD, kg/m³
  double mud_friction = 20;    ///< Kf, viscous mud friction on the hook load, N·s/m

  // Drill string and BHA (3.39)–(3.54).
  double steel_density = 7850;  ///< ρ, kg/m³
  double r_pipe_in = 0.11;  ///< rpi, m
  double r_pipe_out = 0.12; ///< rpo, m
  double r_bha_in = 0.1;    ///< rbi, m
  double r_bha_out = 0.2;   ///< rbo, m
  double pipe_length = 10;  ///< LP, m
  double bha_length = 1;    ///< Lb, m
  double shear_modulus = 78e9;  ///< G, Pa
  double i_top_drive = 130; ///< Irc, top-drive inertia, kg·m²
  double k_table = 0.473;   ///< the table's "k" (see StringConvention), N·m/rad or N·m·s/rad
  double c_top = 0.18;      ///< cr, top-drive viscous damping (3.55), N·m·s/rad
  double c_bit = 0.03;      ///< cb, bit viscous damping (3.56), N·m·s/rad
  double c_section = 0.01;  ///< ck, viscous damping of intermediate lumps (3.43), N·m·s/rad
  double t_coulomb_top = 0.5;  ///< Tcr, top-drive Coulomb friction (3.55), N·m
  double stick_band = 0.1 * 0.10471975511965977;  ///< Dw (3.57), rad/s; 9.1.2 uses 0.1 rpm
  double stribeck_decay = 0.9;  ///< γb (3.61), s/rad
  double mu_static_bit = 0.2;   ///< μsb (3.59)
  double mu_coulomb_bit = 0.1;  ///< μcb (3.62)
  double bit_radius = 0.3;      ///< Rb, m

  // Drag bit (3.21)–(3.34).
  double blades = 8;        ///< nb
  double wear_flat = 0.02;  ///< ln, wear-flat width, m
  double xi = 0.6;          ///< ξ, vertical/horizontal force ratio rock–cutter
  double mu_rock = 0.6;     ///< μ, rate-independent friction steel on rock
  double gamma_wear = 1.2;  ///< γ, orientation/distribution of the wear flats
  double omega_guard = 0.1 * 0.10471975511965977;  ///< ε0 in (3.32): ω floor in d = 2πv/max(ω, ε0), rad/s

  // Vibration absorber / shock sub (5.80).
  double k_absorber = 1e-4;  ///< ka, N·m/rad
  double c_absorber = 4e-4;  ///< ca, N·m·s/rad

  // Actuators (3.1) and limits.
  /// ωn of the second-order actuator (3.1), rad/s. The thesis gives no value. The thesis's own
  /// controller gains (Appendices B, C) need an actuator far faster than this: with 200 rad/s the
  /// vertical CPID limit-cycles, from about 1e4 rad/s on it tracks as with an ideal actuator, so
  /// the chapter-9 comparison jobs override it (docs/controllers.md).
  double actuator_wn = 200;
  double actuator_zeta = 1;     ///< ζ of the actuator
  double drawworks_torque_max = 1e5;  ///< motor torque saturation of the drawworks, N·m
  double top_drive_torque_max = 1e5;  ///< motor torque saturation of the top drive, N·m

  // The rig's physical envelope (parameters.md, Table 9.x): a simulated run beyond it is reported
  // (apps/simulate/envelope_check.h) and a tuning step into it rejected.
  double max_hook_speed = 120 * 0.3048 / 60;  ///< VSLmax, the drawworks' speed with no pipes, m/s (120 ft/min)
  double max_rotary_speed = 220 * 0.10471975511965977;  ///< ωmax, the top drive's speed limit, rad/s (220 rpm)
  double top_travel_limit = -99.5 * 0.3048;  ///< TTL, the highest hook position (x is positive down), m

  std::string name = "field";   ///< preset name, echoed into outputs
};

/// Appendix A, Simulink (field rig) column.
RigParams FieldRig();
/// Appendix A, prototype column (chapter 10); RG = 1400/32 as 10.1.1 and 10.4.3 use it.
RigParams PrototypeRig();
/// "field" or "prototype"; throws InputError naming the preset otherwise.
RigParams RigPreset(std::string_view name);

/// One overridable key of RigParams: its job-file name, its SI unit and a pointer to the member.
struct RigParamEntry {
  std::string_view key;
  std::string_view unit;
  std::string_view meaning;
  double RigParams::*member;
  bool must_be_positive;
};
/// Every key a job file may override under [rig.override], with its unit.
const std::vector<RigParamEntry>& RigParamTable();
/// Sets `key` to `value` (SI), or throws InputError naming the key (unknown key, non-finite value,
/// or a non-positive value where the physics requires a positive one).
void SetRigParam(RigParams& params, std::string_view key, double value, std::string_view where);
/// Throws InputError if the set is not physically usable (e.g. rpi ≥ rpo, μcb ≥ μsb).
void ValidateRigParams(const RigParams& params, std::string_view where);

}  // namespace derrick::model
