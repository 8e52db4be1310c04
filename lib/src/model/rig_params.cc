#include "derrick/model/rig_params.h"

#include <cmath>
#include <sstream>

#include "derrick/input_error.h"

namespace derrick::model {

RigParams FieldRig() { return RigParams{}; }

RigParams PrototypeRig() {
  RigParams p;
  p.name = "prototype";
  p.rg = 1400.0 / 32.0;  // Appendix A prints 1400/3; 10.1.1 and the torque check of 10.4.3 use 1400/32.
  p.lines = 2;
  p.r1 = 0.055;
  p.r2 = 0.05;
  p.m_disk = 0.5;
  p.r_disk = 0.085;
  p.m_cable0 = 1;
  p.m_cyl0 = 2;
  p.r_cable = 0.0012;
  p.m_cable_per_m = 0.1;
  p.m_top = 100;
  p.rows = 20;
  p.layers = 1;
  // 10.4.1: the prototype hangs in air (BF = 1) and has no mud friction (Kf = 0).
  p.mud_density = 0;
  p.mud_friction = 0;
  // E ≈ 1 for the prototype (Appendix A): a lossless sheave.
  p.sheave_efficiency = 1.0;
  // The prototype motor: 0.75 kW, 5.1 N·m nominal (10.1); its drive limits torque at about 3× nominal.
  p.drawworks_torque_max = 15;
  p.actuator_wn = 300;
  // Its envelope (parameters.md): VSLmax 8 ft/min, TTL −7 ft; the thesis gives no ωmax for it.
  p.max_hook_speed = 8 * 0.3048 / 60;
  p.top_travel_limit = -7 * 0.3048;
  return p;
}

RigParams RigPreset(std::string_view name) {
  if (name == "field") return FieldRig();
  if (name == "prototype") return PrototypeRig();
  throw InputError("unknown rig preset '" + std::string(name) + "': expected \"field\" or \"prototype\"");
}

const std::vector<RigParamEntry>& RigParamTable() {
  using P = RigParams;
  static const std::vector<RigParamEntry> table = {
      {"g", "m/s2", "gravity", &P::g, true},
      {"rg", "1", "gearbox ratio RG (3.2)", &P::rg, true},
      {"lines", "1", "cable lines n through the sheaves", &P::lines, true, true},
      {"sheave_efficiency", "1", "K of (3.10)", &P::sheave_efficiency, true},
      {"r1", "m", "drum cylinder radius R1 (3.4)", &P::r1, true},
      {"r2", "m", "cylinder radius R2 in the drum inertia (3.8)", &P::r2, true},
      {"m_disk", "kg", "mass of each drum disc (3.8)", &P::m_disk, false},
      {"r_disk", "m", "radius of each drum disc (3.8)", &P::r_disk, false},
      {"m_cable0", "kg", "cable mass at x = 0 (3.6)", &P::m_cable0, false},
      {"m_cyl0", "kg", "drum cylinder mass at x = 0 (3.7)", &P::m_cyl0, false},
      {"r_cable", "m", "cable radius rc (3.4)", &P::r_cable, true},
      {"m_cable_per_m", "kg/m", "cable mass per metre mca1 (3.6)", &P::m_cable_per_m, false},
      {"m_top", "kg", "top-drive / hook mass mT (3.5)", &P::m_top, true},
      {"rows", "1", "turns of cable per drum layer i (3.4)", &P::rows, true, true},
      {"layers", "1", "cable layers on the drum at x = 0, j (3.4)", &P::layers, false, true},
      {"hook_density", "kg/m3", "hook-load density HD (3.13)", &P::hook_density, true},
      {"pipe_mass", "kg", "mass of one drill pipe MP", &P::pipe_mass, false},
      {"mud_density", "kg/m3", "mud density MD (3.13)", &P::mud_density, false},
      {"mud_friction", "N.s/m", "mud viscous friction Kf (3.14)", &P::mud_friction, false},
      {"steel_density", "kg/m3", "pipe and BHA density (3.40)", &P::steel_density, true},
      {"r_pipe_in", "m", "pipe inner radius rpi (3.39)", &P::r_pipe_in, false},
      {"r_pipe_out", "m", "pipe outer radius rpo (3.39)", &P::r_pipe_out, true},
      {"r_bha_in", "m", "BHA inner radius rbi (3.39)", &P::r_bha_in, false},
      {"r_bha_out", "m", "BHA outer radius rbo (3.39)", &P::r_bha_out, true},
      {"pipe_length", "m", "length of one pipe LP (3.39)", &P::pipe_length, true},
      {"bha_length", "m", "BHA length Lb (3.42)", &P::bha_length, true},
      {"shear_modulus", "Pa", "pipe shear modulus G (3.39)", &P::shear_modulus, true},
      {"i_top_drive", "kg.m2", "top-drive inertia Irc (3.40)", &P::i_top_drive, true},
      {"k_table", "N.m/rad", "the table's k (stiffness in the thesis convention)", &P::k_table, false},
      {"c_top", "N.m.s/rad", "top-drive viscous damping cr (3.55)", &P::c_top, false},
      {"c_bit", "N.m.s/rad", "bit viscous damping cb (3.56)", &P::c_bit, false},
      {"c_section", "N.m.s/rad", "viscous damping ck of intermediate lumps (3.43)", &P::c_section, false},
      {"t_coulomb_top", "N.m", "top-drive Coulomb friction Tcr (3.55)", &P::t_coulomb_top, false},
      {"stick_band", "rad/s", "stick band half-width Dw (3.57)", &P::stick_band, true},
      {"stribeck_decay", "s/rad", "Stribeck decay gamma_b (3.61)", &P::stribeck_decay, false},
      {"mu_static_bit", "1", "static bit friction mu_sb (3.59)", &P::mu_static_bit, false},
      {"mu_coulomb_bit", "1", "Coulomb bit friction mu_cb (3.62)", &P::mu_coulomb_bit, false},
      {"bit_radius", "m", "bit radius Rb (3.25)", &P::bit_radius, true},
      {"blades", "1", "number of blades nb (3.26)", &P::blades, true, true},
      {"wear_flat", "m", "wear-flat width ln (3.26)", &P::wear_flat, false},
      {"xi", "1", "vertical/horizontal force ratio xi (3.25)", &P::xi, true},
      {"mu_rock", "1", "rate-independent friction mu (3.22)", &P::mu_rock, false},
      {"gamma_wear", "1", "wear-flat orientation gamma (3.26)", &P::gamma_wear, false},
      {"omega_guard", "rad/s", "floor eps0 of omega in the depth of cut (3.32)", &P::omega_guard, true},
      {"k_absorber", "N.m/rad", "shock-sub stiffness ka (5.80)", &P::k_absorber, false},
      {"c_absorber", "N.m.s/rad", "shock-sub damping ca (5.80)", &P::c_absorber, false},
      {"actuator_wn", "rad/s", "actuator natural frequency (3.1)", &P::actuator_wn, true},
      {"actuator_zeta", "1", "actuator damping ratio (3.1)", &P::actuator_zeta, true},
      {"drawworks_torque_max", "N.m", "drawworks motor torque saturation (3.1)", &P::drawworks_torque_max, true},
      {"top_drive_torque_max", "N.m", "top-drive motor torque saturation (3.1)", &P::top_drive_torque_max, true},
      {"max_hook_speed", "m/s", "envelope: the drawworks' maximum hook speed VSLmax", &P::max_hook_speed, true},
      {"max_rotary_speed", "rad/s", "envelope: the top drive's maximum speed omega_max", &P::max_rotary_speed, true},
  };
  return table;
}

void SetRigParam(RigParams& params, std::string_view key, double value, std::string_view where) {
  for (const auto& e : RigParamTable()) {
    if (e.key != key) continue;
    if (!std::isfinite(value)) {
      throw InputError(std::string(where) + ": rig parameter '" + std::string(key) + "' must be a finite number");
    }
    if (value < 0.0 || (e.must_be_positive && value == 0.0)) {
      std::ostringstream os;
      os << where << ": rig parameter '" << key << "' = " << value << " " << e.unit << " is not physical: expected "
         << (e.must_be_positive ? "> 0" : ">= 0") << " (" << e.meaning << ")";
      throw InputError(os.str());
    }
    if (e.whole_number && value != std::floor(value)) {
      std::ostringstream os;
      os << where << ": rig parameter '" << key << "' = " << value << " is a count: expected a whole number (" << e.meaning << ")";
      throw InputError(os.str());
    }
    params.*(e.member) = value;
    return;
  }
  std::string known;
  for (const auto& e : RigParamTable()) known += (known.empty() ? "" : ", ") + std::string(e.key);
  throw InputError(std::string(where) + ": unknown rig parameter '" + std::string(key) + "' (known: " + known + ")");
}

void ValidateRigParams(const RigParams& p, std::string_view where) {
  auto fail = [&](const std::string& what) { throw InputError(where.empty() ? what : std::string(where) + ": " + what); };
  if (p.r_pipe_in >= p.r_pipe_out) fail("r_pipe_in must be smaller than r_pipe_out");
  if (p.r_bha_in >= p.r_bha_out) fail("r_bha_in must be smaller than r_bha_out");
  if (p.mu_coulomb_bit > p.mu_static_bit) fail("mu_coulomb_bit must not exceed mu_static_bit (3.61)");
  if (p.mud_density >= p.hook_density) fail("mud_density must be below hook_density, or the load floats (3.13)");
  if (p.sheave_efficiency > 1.0) fail("sheave_efficiency must be at most 1 (3.10)");
  if (p.rows != std::floor(p.rows) || p.layers != std::floor(p.layers)) fail("rows and layers must be whole numbers (3.4)");
}

}  // namespace derrick::model
