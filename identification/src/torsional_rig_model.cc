// The Jet instantiation of the torsional rig model lives here (greybox_model.h: one translation
// unit per model).

#include "derrick/identification/torsional_rig_model.h"

#include <cmath>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::identification {
namespace {

// Parameter order: inertia, stiffness, damping, stick_band, then the law's.
enum Common { kInertia = 0, kStiffness, kDamping, kStickBand, kLaw };

struct TorsionalRig {
  BitLaw law;
  BitLawScaling scaling;
  StickModel stick;

  GreyBoxSignature signature() const {
    GreyBoxSignature s;
    s.name = "torsional_rig/" + ToString(law) + (scaling == BitLawScaling::kWob ? "*wob" : "") +
             (stick == StickModel::kSmooth ? "~smooth" : "");
    s.states = {{"twist", "rad", "φ_top − φ_bit"}, {"bit_speed", "rad/s", "ω_b"}};
    s.inputs = {{"top_speed", "rad/s", "the measured top (motor-side) speed, prescribed"},
                {"wob", "N", "the weight on bit (scales the friction levels with scaling = \"wob\")"}};
    const bool wob = scaling == BitLawScaling::kWob;
    // With "wob" the levels are torques per newton of weight on bit, μ·R_b (3.59)–(3.60), in m.
    const std::string level = wob ? "m" : "N.m";
    const std::string per = wob ? "_per_wob" : "";
    s.parameters = {{"inertia", "kg.m2", "J, the bit-end inertia"},
                    {"stiffness", "N.m/rad", "k, the string's torsional stiffness"},
                    {"damping", "N.m.s/rad", "c, the string's internal damping"},
                    {"stick_band", "rad/s",
                     stick == StickModel::kSmooth ? "ε of the tanh(ω/ε) that replaces the stick"
                                                  : "D_w, the stick band of (3.57)"}};
    if (law != BitLaw::kCoulombViscous) {
      s.parameters.push_back({"static_excess" + per, level,
                              wob ? "(μ_s − μ_c)·R_b: the static level's excess per newton of weight on bit"
                                  : "T_s − T_c, the static level's excess over the Coulomb level"});
    }
    s.parameters.push_back({"coulomb" + per, level,
                            wob ? "μ_c·R_b: the Coulomb level per newton of weight on bit" : "T_c, the Coulomb level"});
    if (law == BitLaw::kKarnopp) s.parameters.push_back({"decay", "s/rad", "γ_b of (3.61)"});
    if (law == BitLaw::kStribeck) s.parameters.push_back({"stribeck_speed", "rad/s", "v_s, the Stribeck speed"});
    s.parameters.push_back({"viscous", "N.m.s/rad", "c_b, the bit's viscous friction (3.56)"});
    s.outputs = {{"bit_speed", "rad/s", "ω_b"}, {"bit_torque", "N.m", "T_b, the torque on bit (3.56)"}};
    return s;
  }

  // T_b and the string torque T_e at (x, u).
  template <typename T>
  void Torques(const T* x, const double* u, const T* p, T& applied, T& bit) const {
    const T& theta = x[0];
    const T& wb = x[1];
    const double scale = scaling == BitLawScaling::kWob ? u[1] : 1.0;
    int i = kLaw;
    // The static level as the Coulomb level plus an excess ≥ 0: "dynamic ≤ static" is then a bound.
    const T excess = law == BitLaw::kCoulombViscous ? T(0.0) : T(scale) * p[i++];
    const T tc = T(scale) * p[i++];
    const T ts = tc + excess;
    const T& shape_parameter = p[i];
    if (law == BitLaw::kKarnopp || law == BitLaw::kStribeck) ++i;
    const T& cb = p[i];
    const T stat = law == BitLaw::kCoulombViscous ? tc : ts;
    applied = p[kStiffness] * theta + p[kDamping] * (T(u[0]) - wb);
    T dry;
    if (stick == StickModel::kSmooth) {
      // The sliding law through zero speed, tanh(ω/ε) for the sign: smooth, so the simulation's
      // derivatives include what the switch's event times would carry.
      using std::exp;
      using std::tanh;
      T level = tc;
      if (law == BitLaw::kKarnopp) level = tc + (stat - tc) * exp(-shape_parameter * Abs(wb));
      if (law == BitLaw::kStribeck) {
        const T v = wb / shape_parameter;
        level = tc + (stat - tc) * exp(-v * v);
      }
      if (law == BitLaw::kCoulomb) level = tc;  // no static excess without a stick phase to hold it
      dry = level * tanh(wb / p[kStickBand]);
    } else if (std::abs(ValueOf(wb)) < ValueOf(p[kStickBand])) {
      const T net = applied - cb * wb;  // (3.58): every torque on the bit but its own friction
      dry = std::abs(ValueOf(net)) <= ValueOf(stat) ? net : stat * Sign(net);
    } else {
      using std::exp;
      T level = tc;
      if (law == BitLaw::kKarnopp) level = tc + (stat - tc) * exp(-shape_parameter * Abs(wb));
      if (law == BitLaw::kStribeck) {
        const T v = wb / shape_parameter;
        level = tc + (stat - tc) * exp(-v * v);
      }
      dry = level * Sign(wb);
    }
    bit = cb * wb + dry;
  }

  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    T applied, bit;
    Torques(x, u, p, applied, bit);
    xdot[0] = T(u[0]) - x[1];
    xdot[1] = (applied - bit) / p[kInertia];
  }

  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    T applied, bit;
    Torques(x, u, p, applied, bit);
    y[0] = x[1];
    y[1] = bit;
  }
};

}  // namespace

BitLaw ParseBitLaw(const std::string& name) {
  if (name == "karnopp") return BitLaw::kKarnopp;
  if (name == "coulomb") return BitLaw::kCoulomb;
  if (name == "coulomb_viscous") return BitLaw::kCoulombViscous;
  if (name == "stribeck") return BitLaw::kStribeck;
  throw InputError("unknown bit law '" + name + "' (expected \"karnopp\", \"coulomb\", \"coulomb_viscous\" or \"stribeck\")");
}

std::string ToString(BitLaw law) {
  switch (law) {
    case BitLaw::kKarnopp: return "karnopp";
    case BitLaw::kCoulomb: return "coulomb";
    case BitLaw::kCoulombViscous: return "coulomb_viscous";
    case BitLaw::kStribeck: return "stribeck";
  }
  return "?";
}

std::unique_ptr<GreyBoxModel> MakeTorsionalRigModel(BitLaw law, BitLawScaling scaling, StickModel stick) {
  return std::make_unique<GreyBoxModelOf<TorsionalRig>>(TorsionalRig{law, scaling, stick});
}

}  // namespace derrick::identification
