// The Jet instantiation of the torsional rig model lives here (greybox_model.h: one translation
// unit per model).

#include "derrick/identification/torsional_rig_model.h"

#include <cmath>
#include <string>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::identification {
namespace {

// Parameter order: inertia, stiffness, damping, stick_band, then the law's.
enum Common { kInertia = 0, kStiffness, kDamping, kStickBand, kLaw };

// State layout for n elements: the twists θ_1 … θ_n of the n sections (node 0 is the top, node n
// the bit), then the speeds ω_1 … ω_{n−1} of the intermediate nodes, then ω_b.
struct TorsionalRig {
  BitLaw law;
  BitLawScaling scaling;
  StickModel stick;
  int elements;

  int BitSpeed() const { return 2 * elements - 1; }
  int StringInertia() const { return static_cast<int>(signature_parameters()); }
  size_t signature_parameters() const {
    size_t n = 4 + 2;  // common + coulomb + viscous
    if (law != BitLaw::kCoulombViscous) ++n;
    if (law == BitLaw::kKarnopp || law == BitLaw::kStribeck) ++n;
    return n;
  }

  GreyBoxSignature signature() const {
    GreyBoxSignature s;
    s.name = "torsional_rig/" + ToString(law) + (scaling == BitLawScaling::kWob ? "*wob" : "") +
             (stick == StickModel::kSmooth ? "~smooth" : "") + (elements > 1 ? "/n=" + std::to_string(elements) : "");
    if (elements == 1) {
      s.states = {{"twist", "rad", "φ_top − φ_bit"}};
    } else {
      for (int i = 1; i <= elements; ++i) {
        s.states.push_back({"twist" + std::to_string(i), "rad", "the twist of section " + std::to_string(i)});
      }
      for (int i = 1; i < elements; ++i) {
        s.states.push_back({"speed" + std::to_string(i), "rad/s", "the speed of node " + std::to_string(i)});
      }
    }
    s.states.push_back({"bit_speed", "rad/s", "ω_b"});
    s.inputs = {{"top_speed", "rad/s", "the measured top (motor-side) speed, prescribed"},
                {"wob", "N", "the weight on bit (scales the friction levels with scaling = \"wob\")"}};
    const bool wob = scaling == BitLawScaling::kWob;
    // With "wob" the levels are torques per newton of weight on bit, μ·R_b (3.59)–(3.60), in m.
    const std::string level = wob ? "m" : "N.m";
    const std::string per = wob ? "_per_wob" : "";
    s.parameters = {{"inertia", "kg.m2", "J, the bit-end inertia", PhysicalRange::kPositive},
                    {"stiffness", "N.m/rad", "k, the string's torsional stiffness", PhysicalRange::kPositive},
                    {"damping", "N.m.s/rad", "c, the string's internal damping", PhysicalRange::kNonNegative},
                    {"stick_band", "rad/s",
                     stick == StickModel::kSmooth ? "ε of the tanh(ω/ε) that replaces the stick"
                                                  : "D_w, the stick band of (3.57)",
                     PhysicalRange::kPositive}};
    if (law != BitLaw::kCoulombViscous) {
      s.parameters.push_back({"static_excess" + per, level,
                              wob ? "(μ_s − μ_c)·R_b: the static level's excess per newton of weight on bit"
                                  : "T_s − T_c, the static level's excess over the Coulomb level",
                              PhysicalRange::kNonNegative});
    }
    s.parameters.push_back({"coulomb" + per, level,
                            wob ? "μ_c·R_b: the Coulomb level per newton of weight on bit" : "T_c, the Coulomb level",
                            PhysicalRange::kNonNegative});
    if (law == BitLaw::kKarnopp) s.parameters.push_back({"decay", "s/rad", "γ_b of (3.61)", PhysicalRange::kNonNegative});
    if (law == BitLaw::kStribeck) s.parameters.push_back({"stribeck_speed", "rad/s", "v_s, the Stribeck speed", PhysicalRange::kPositive});
    s.parameters.push_back({"viscous", "N.m.s/rad", "c_b, the bit's viscous friction (3.56)", PhysicalRange::kNonNegative});
    if (elements > 1) {
      s.parameters.push_back({"string_inertia", "kg.m2", "the string's inertia, lumped equally on its inner nodes",
                              PhysicalRange::kPositive});
    }
    s.outputs = {{"bit_speed", "rad/s", "ω_b"}, {"bit_torque", "N.m", "T_b, the torque on bit (3.56)"}};
    return s;
  }

  // The torque section i (1-based) transmits: n sections in series make the total k and c.
  template <typename T>
  T SectionTorque(const T* x, const double* u, const T* p, int i) const {
    const T above = i == 1 ? T(u[0]) : x[elements + i - 2];
    const T below = i == elements ? x[BitSpeed()] : x[elements + i - 1];
    const T n(static_cast<double>(elements));
    return n * p[kStiffness] * x[i - 1] + n * p[kDamping] * (above - below);
  }

  // The sliding level of the law at |ω|.
  template <typename T>
  T SlidingLevel(const T& w, const T& tc, const T& stat, const T& shape_parameter) const {
    using std::exp;
    if (law == BitLaw::kKarnopp) return tc + (stat - tc) * exp(-shape_parameter * Abs(w));
    if (law == BitLaw::kStribeck) {
      const T v = w / shape_parameter;
      return tc + (stat - tc) * exp(-v * v);
    }
    return tc;
  }

  // T_b and the string torque T_e on the bit at (x, u).
  template <typename T>
  void Torques(const T* x, const double* u, const T* p, T& applied, T& bit) const {
    const T& wb = x[BitSpeed()];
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
    applied = SectionTorque(x, u, p, elements);
    T dry;
    if (stick == StickModel::kSmooth) {
      // The sliding law through zero speed, tanh(ω/ε) for the sign: smooth, so the simulation's
      // derivatives include what the switch's event times would carry. (Coulomb: no static excess
      // without a stick phase to hold it.)
      using std::tanh;
      dry = SlidingLevel(wb, tc, stat, shape_parameter) * tanh(wb / p[kStickBand]);
    } else if (std::abs(ValueOf(wb)) < ValueOf(p[kStickBand])) {
      const T net = applied - cb * wb;  // (3.58): every torque on the bit but its own friction
      dry = std::abs(ValueOf(net)) <= ValueOf(stat) ? net : stat * Sign(net);
    } else {
      dry = SlidingLevel(wb, tc, stat, shape_parameter) * Sign(wb);
    }
    bit = cb * wb + dry;
  }

  // The switch's events (3.57), the bit entering or leaving the stick band and the torque on the
  // bit reaching the static level, are not declared (no num_events()): with them located by the
  // engine (greybox_fit.cc, which gets the switching time's derivative right on a model with one
  // switch), the Jet sensitivities still differed from central differences by 10-20 % after the
  // first stick on the model's own limit cycle, and depended on the width of the step past each
  // switch. Karnopp's stick holds the bit at the band's edge, so a stick's end is followed at once
  // by the band's exit, two switches microseconds apart; and where the applied torque lies between
  // the sliding level at the band's edge and the static level, the bit chatters on the edge (a
  // sliding mode: slip decelerates it into the band, the breakaway transient pushes it out), more
  // switches per step than the cuts follow, and the event-located simulation itself did not
  // converge with the step. The fixed-step simulation is kept (docs/identification.md).

  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    T applied, bit;
    Torques(x, u, p, applied, bit);
    // Twists: the speed above a section minus the speed below it.
    for (int i = 1; i <= elements; ++i) {
      const T above = i == 1 ? T(u[0]) : x[elements + i - 2];
      const T below = i == elements ? x[BitSpeed()] : x[elements + i - 1];
      xdot[i - 1] = above - below;
    }
    // Inner nodes: the string's inertia shared among them.
    if (elements > 1) {
      const T node_inertia = p[StringInertia()] / T(static_cast<double>(elements - 1));
      for (int i = 1; i < elements; ++i) {
        xdot[elements + i - 1] = (SectionTorque(x, u, p, i) - SectionTorque(x, u, p, i + 1)) / node_inertia;
      }
    }
    xdot[BitSpeed()] = (applied - bit) / p[kInertia];
  }

  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    T applied, bit;
    Torques(x, u, p, applied, bit);
    y[0] = x[BitSpeed()];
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

std::unique_ptr<GreyBoxModel> MakeTorsionalRigModel(BitLaw law, BitLawScaling scaling, StickModel stick, int elements) {
  if (elements < 1 || elements > 100) throw InputError("torsional rig model: elements must be in 1 ... 100");
  return std::make_unique<GreyBoxModelOf<TorsionalRig>>(TorsionalRig{law, scaling, stick, elements});
}

}  // namespace derrick::identification
