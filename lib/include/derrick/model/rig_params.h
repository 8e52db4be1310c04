#pragma once

#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "derrick/scalar.h"

namespace derrick::model {

/// A scalar converted to U: a Jet keeps only its value when U is double.
template <typename U, typename T>
U ScalarCast(const T& x) {
  if constexpr (std::is_same_v<U, double>) {
    return ValueOf(x);
  } else {
    return U(x);
  }
}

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
/// The scalar T is double for a rig's constants as data (RigParams) and a ceres::Jet where a
/// simulation is differentiated with respect to a plant parameter (a grey-box fit of the string
/// stiffness, a friction coefficient or the hook mass): every Make*Params factory of lib/model
/// takes BasicRigParams of any scalar, so each constant can be a free parameter. cast<U>()
/// converts between scalars, as Drake's systems do; RigParams is the double instantiation.
template <typename T>
struct BasicRigParams {
  // Hoisting system (3.2)–(3.20).
  T g = T(9.81);          ///< gravity, m/s²
  T rg = T(10);           ///< gearbox ratio RG (3.2)–(3.3)
  T lines = T(6);         ///< n, number of cable lines through the sheaves
  T sheave_efficiency = T(0.9615);  ///< K in (3.10), efficiency between sheave and cable
  T r1 = T(0.381);        ///< R1, drum cylinder radius (bare), m
  T r2 = T(0.32);         ///< R2, cylinder radius used in the drum inertia (3.8), m
  T m_disk = T(200);      ///< mass of each drum disc, kg
  T r_disk = T(1.2);      ///< radius of each disc, m
  T m_cable0 = T(1000);   ///< mca0, cable mass at x = 0, kg
  T m_cyl0 = T(500);      ///< mcyl0, drum cylinder mass at x = 0, kg
  T r_cable = T(0.01);    ///< rc, cable radius, m
  T m_cable_per_m = T(1); ///< mca1, cable mass per metre, kg/m
  T m_top = T(50000);     ///< mT, top-drive (hook) mass, kg
  T rows = T(20);         ///< i, turns of cable per layer on the drum
  T layers = T(10);       ///< j, layers of cable wound on the drum at x = 0
  T hook_density = T(7500);  ///< HD, density of the hook load, kg/m³
  T pipe_mass = T(1000);  ///< MP, mass of one drill pipe, kg
  T mud_density = T(1400);   ///< MD, kg/m³
  T mud_friction = T(20);    ///< Kf, viscous mud friction on the hook load, N·s/m

  // Drill string and BHA (3.39)–(3.54).
  T steel_density = T(7850);  ///< ρ, kg/m³
  T r_pipe_in = T(0.11);  ///< rpi, m
  T r_pipe_out = T(0.12); ///< rpo, m
  T r_bha_in = T(0.1);    ///< rbi, m
  T r_bha_out = T(0.2);   ///< rbo, m
  T pipe_length = T(10);  ///< LP, m
  T bha_length = T(1);    ///< Lb, m
  T shear_modulus = T(78e9);  ///< G, Pa
  T i_top_drive = T(130); ///< Irc, top-drive inertia, kg·m²
  T k_table = T(0.473);   ///< the table's "k" (see StringConvention), N·m/rad or N·m·s/rad
  T c_top = T(0.18);      ///< cr, top-drive viscous damping (3.55), N·m·s/rad
  T c_bit = T(0.03);      ///< cb, bit viscous damping (3.56), N·m·s/rad
  T c_section = T(0.01);  ///< ck, viscous damping of intermediate lumps (3.43), N·m·s/rad
  T t_coulomb_top = T(0.5);  ///< Tcr, top-drive Coulomb friction (3.55), N·m
  T stick_band = T(0.1 * 0.10471975511965977);  ///< Dw (3.57), rad/s; 9.1.2 uses 0.1 rpm
  T stribeck_decay = T(0.9);  ///< γb (3.61), s/rad
  T mu_static_bit = T(0.2);   ///< μsb (3.59)
  T mu_coulomb_bit = T(0.1);  ///< μcb (3.62)
  T bit_radius = T(0.3);      ///< Rb, m

  // Drag bit (3.21)–(3.34).
  T blades = T(8);        ///< nb
  T wear_flat = T(0.02);  ///< ln, wear-flat width, m
  T xi = T(0.6);          ///< ξ, vertical/horizontal force ratio rock–cutter
  T mu_rock = T(0.6);     ///< μ, rate-independent friction steel on rock
  T gamma_wear = T(1.2);  ///< γ, orientation/distribution of the wear flats
  T omega_guard = T(0.1 * 0.10471975511965977);  ///< ε0 in (3.32): ω floor in d = 2πv/max(ω, ε0), rad/s

  // Vibration absorber / shock sub (5.80).
  T k_absorber = T(1e-4);  ///< ka, N·m/rad
  T c_absorber = T(4e-4);  ///< ca, N·m·s/rad

  // Actuators (3.1) and limits.
  /// ωn of the second-order actuator (3.1), rad/s. The thesis gives no value. The thesis's own
  /// controller gains (Appendices B, C) need an actuator far faster than this: with 200 rad/s the
  /// vertical CPID limit-cycles, from about 1e4 rad/s on it tracks as with an ideal actuator, so
  /// the chapter-9 comparison jobs override it (docs/controllers.md).
  T actuator_wn = T(200);
  T actuator_zeta = T(1);     ///< ζ of the actuator
  T drawworks_torque_max = T(1e5);  ///< motor torque saturation of the drawworks, N·m
  T top_drive_torque_max = T(1e5);  ///< motor torque saturation of the top drive, N·m

  // The rig's physical envelope (parameters.md, Table 9.x): a simulated run beyond it is reported
  // (lib/loop/envelope_check.h) and a tuning step into it rejected.
  T max_hook_speed = T(120 * 0.3048 / 60);  ///< VSLmax, the drawworks' speed with no pipes, m/s (120 ft/min)
  T max_rotary_speed = T(220 * 0.10471975511965977);  ///< ωmax, the top drive's speed limit, rad/s (220 rpm)
  T top_travel_limit = T(-99.5 * 0.3048);  ///< TTL, the highest hook position (x is positive down), m

  std::string name = "field";   ///< preset name, echoed into outputs

  /// The same rig in scalar U (double → Jet seeds no derivative; Jet → double keeps the values).
  template <typename U>
  BasicRigParams<U> cast() const {
    BasicRigParams<U> out;
    out.name = name;
    ZipRigFields(*this, out, [](const auto& from, auto& to) { to = ScalarCast<U>(from); });
    return out;
  }
};

using RigParams = BasicRigParams<double>;

/// Every numeric field of two rig parameter sets, in declaration order: f(a.field, b.field). The one
/// list behind cast<U>(); tests/lib/model/rig_params_scalar_test.cc checks it against RigParamTable().
template <class A, class B, class F>
void ZipRigFields(A& a, B& b, F&& f) {
  f(a.g, b.g);
  f(a.rg, b.rg);
  f(a.lines, b.lines);
  f(a.sheave_efficiency, b.sheave_efficiency);
  f(a.r1, b.r1);
  f(a.r2, b.r2);
  f(a.m_disk, b.m_disk);
  f(a.r_disk, b.r_disk);
  f(a.m_cable0, b.m_cable0);
  f(a.m_cyl0, b.m_cyl0);
  f(a.r_cable, b.r_cable);
  f(a.m_cable_per_m, b.m_cable_per_m);
  f(a.m_top, b.m_top);
  f(a.rows, b.rows);
  f(a.layers, b.layers);
  f(a.hook_density, b.hook_density);
  f(a.pipe_mass, b.pipe_mass);
  f(a.mud_density, b.mud_density);
  f(a.mud_friction, b.mud_friction);
  f(a.steel_density, b.steel_density);
  f(a.r_pipe_in, b.r_pipe_in);
  f(a.r_pipe_out, b.r_pipe_out);
  f(a.r_bha_in, b.r_bha_in);
  f(a.r_bha_out, b.r_bha_out);
  f(a.pipe_length, b.pipe_length);
  f(a.bha_length, b.bha_length);
  f(a.shear_modulus, b.shear_modulus);
  f(a.i_top_drive, b.i_top_drive);
  f(a.k_table, b.k_table);
  f(a.c_top, b.c_top);
  f(a.c_bit, b.c_bit);
  f(a.c_section, b.c_section);
  f(a.t_coulomb_top, b.t_coulomb_top);
  f(a.stick_band, b.stick_band);
  f(a.stribeck_decay, b.stribeck_decay);
  f(a.mu_static_bit, b.mu_static_bit);
  f(a.mu_coulomb_bit, b.mu_coulomb_bit);
  f(a.bit_radius, b.bit_radius);
  f(a.blades, b.blades);
  f(a.wear_flat, b.wear_flat);
  f(a.xi, b.xi);
  f(a.mu_rock, b.mu_rock);
  f(a.gamma_wear, b.gamma_wear);
  f(a.omega_guard, b.omega_guard);
  f(a.k_absorber, b.k_absorber);
  f(a.c_absorber, b.c_absorber);
  f(a.actuator_wn, b.actuator_wn);
  f(a.actuator_zeta, b.actuator_zeta);
  f(a.drawworks_torque_max, b.drawworks_torque_max);
  f(a.top_drive_torque_max, b.top_drive_torque_max);
  f(a.max_hook_speed, b.max_hook_speed);
  f(a.max_rotary_speed, b.max_rotary_speed);
  f(a.top_travel_limit, b.top_travel_limit);
}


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
  bool whole_number = false;  ///< a count (cable lines, blades, layers): 1.5 lines was accepted
};
/// Every key a job file may override under [rig.override], with its unit.
const std::vector<RigParamEntry>& RigParamTable();
/// Sets `key` to `value` (SI), or throws InputError naming the key (unknown key, non-finite value,
/// or a non-positive value where the physics requires a positive one).
void SetRigParam(RigParams& params, std::string_view key, double value, std::string_view where);
/// Throws InputError if the set is not physically usable (e.g. rpi ≥ rpo, μcb ≥ μsb), its message
/// prefixed with `where` (none when empty).
void ValidateRigParams(const RigParams& params, std::string_view where);

}  // namespace derrick::model
