#include "simulate/controller_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "derrick/control/adrc.h"
#include "derrick/control/controller_presets.h"
#include "derrick/control/cpid.h"
#include "derrick/control/feedback_error_learning.h"
#include "derrick/control/loop_shaping.h"
#include "derrick/control/pi_controller.h"
#include "derrick/control/smc.h"
#include "derrick/control/soft_torque.h"
#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_string.h"

namespace derrick::app {
namespace {

std::string Upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

// The keys each type accepts besides the common ones, and their presets.
struct TypeKeys {
  std::vector<std::string> numbers, strings, presets;
};
const std::vector<std::string> kCpidKeys = {"po", "io", "do", "no", "pi", "ii", "di", "ni"};
const std::vector<std::string> kAdrcKeys = {"p", "i", "d", "n", "omega0", "b0", "order"};
const std::vector<std::string> kMlpKeys = {"learning_rate", "momentum", "hidden", "seed", "output_scale"};

TypeKeys KeysOf(const std::string& type) {
  auto join = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  if (type == "pi") return {{"kp", "ki"}, {}, {}};
  if (type == "cpid") return {kCpidKeys, {"anti_windup"}, {"field", "field_initial", "prototype", "prototype_10_2"}};
  if (type == "adrc") return {kAdrcKeys, {}, {"field", "field_initial", "prototype", "prototype_10_2"}};
  if (type == "fel1") return {join(kCpidKeys, kMlpKeys), {"anti_windup"}, {"field", "field_initial", "prototype"}};
  if (type == "fel2") return {join(kAdrcKeys, kMlpKeys), {}, {"field", "field_initial", "prototype"}};
  if (type == "lsc") return {{"wc", "m", "n", "k1", "k2"}, {"plant"}, {"field", "prototype", "prototype_10_2"}};
  if (type == "smc") {
    return {{"lambda", "eta", "boundary_layer", "pipes_min", "pipes_max"}, {}, {"field", "field_appendix_b", "prototype"}};
  }
  if (type == "soft_torque") return {{"kp", "ki", "torque_gain", "high_pass"}, {}, {}};
  return {};
}

double Num(const ControllerSpec& s, const std::string& key, double fallback) {
  const auto it = s.numbers.find(key);
  return it == s.numbers.end() ? fallback : it->second;
}
std::string Str(const ControllerSpec& s, const std::string& key, const std::string& fallback) {
  const auto it = s.strings.find(key);
  return it == s.strings.end() ? fallback : it->second;
}

control::AntiWindupMode AntiWindupOf(const ControllerSpec& s) {
  const std::string a = Str(s, "anti_windup", "clamping");
  if (a == "back_calculation") return control::AntiWindupMode::kBackCalculation;
  if (a == "none") return control::AntiWindupMode::kNone;
  return control::AntiWindupMode::kClamping;
}

control::CpidGains<double> CpidGainsOf(const ControllerSpec& s, LoopKind kind) {
  const std::string p = s.preset.empty() ? "field" : s.preset;
  control::CpidGains<double> g;
  if (p == "prototype") g = control::PrototypeCpid<double>();
  else if (p == "prototype_10_2") g = control::PrototypeCpid<double>(control::PrototypeTuning::kTable10_2Optimised);
  else {
    const auto col = p == "field_initial" ? control::TuningColumn::kInitial : control::TuningColumn::kOptimised;
    g = kind == LoopKind::kVertical ? control::FieldVerticalCpid<double>(col) : control::FieldRotationalCpid<double>(col);
  }
  g.outer = {Num(s, "po", g.outer.p), Num(s, "io", g.outer.i), Num(s, "do", g.outer.d), Num(s, "no", g.outer.n)};
  g.inner = {Num(s, "pi", g.inner.p), Num(s, "ii", g.inner.i), Num(s, "di", g.inner.d), Num(s, "ni", g.inner.n)};
  return g;
}

model::HoistPlant<double> DesignHoist(const LoopContext& c) {
  return model::MakeHoistPlant<double>(c.rig->params, c.rig->pipes);
}

// The thesis's vertical controllers act on the hook force uv = (n/r)·τD of (5.41), so Appendix B's
// PID gains are in newtons per m/s. This adapter runs such a controller in force units on the
// motor-torque loop: the measured torque goes in as a force, the force comes out as a torque,
// τM = uv·r/(n·RG) at x = 0 (the drum radius changes by one layer over a trip, a few per cent).
template <class Controller>
class HookForceLoop final {
 public:
  HookForceLoop(Controller c, double torque_per_force) : c_(std::move(c)), k_(torque_per_force) {}
  double Update(control::LoopInput<double> in) {
    in.actuator_torque /= k_;
    return c_.Update(in) * k_;
  }
  void Reset() { c_.Reset(); }

 private:
  Controller c_;
  double k_;
};

double TorquePerHookForce(const LoopContext& c) {
  const auto hoist = DesignHoist(c);
  return control::SmcTorquePerHookForce(hoist.motion().LoadAt(0.0).drum.radius, c.rig->params.lines, c.rig->params.rg);
}

// The limit of a controller that works in the units of its loop: N at the hook, N.m at the top drive.
double LoopLimit(const LoopContext& c) {
  return c.kind == LoopKind::kVertical ? c.torque_max / TorquePerHookForce(c) : c.torque_max;
}

control::Cpid<double> MakeCpid(const ControllerSpec& s, const LoopContext& c) {
  control::CpidOptions<double> o = c.kind == LoopKind::kVertical ? control::VerticalCpidOptions<double>(AntiWindupOf(s))
                                                                 : control::RotationalCpidOptions<double>(AntiWindupOf(s));
  return control::Cpid<double>(CpidGainsOf(s, c.kind), c.sample_time, LoopLimit(c), o);
}

// Wraps a controller that works in the loop's thesis units into the motor-torque loop.
template <class Controller>
AnyLoopController InLoopUnits(const std::string& label, Controller controller, const LoopContext& c) {
  if (c.kind == LoopKind::kVertical) {
    return AnyLoopController(label, HookForceLoop<Controller>(std::move(controller), TorquePerHookForce(c)));
  }
  return AnyLoopController(label, std::move(controller));
}
model::TorsionalString<double> DesignString(const LoopContext& c) {
  model::StringOptions o;
  o.pipes = std::max(1.0, c.rig->pipes);
  o.elements = std::max(1, c.sections - 1);
  o.convention = c.rig->convention;
  o.split = c.rig->split;
  return model::MakeTorsionalString<double>(c.rig->params, o);
}

control::Adrc<double> MakeAdrc(const ControllerSpec& s, const LoopContext& c) {
  const std::string p = s.preset.empty() ? "field" : s.preset;
  // b0: vertical from the rig model at its pipe count, −n·RG/(r·M) of (5.2); rotational 1 as the
  // preset has it, because Appendix C's gains are torque-scale and limit-cycle with b0 = 1/Ir (5.18).
  const double b0 = Num(s, "b0", c.kind == LoopKind::kVertical ? control::VerticalInputGain(DesignHoist(c)) : 1.0);
  control::AdrcGains<double> g;
  if (p == "prototype") g = control::PrototypeAdrc<double>(b0);
  else if (p == "prototype_10_2") g = control::PrototypeAdrc<double>(b0, control::PrototypeTuning::kTable10_2Optimised);
  else if (c.kind == LoopKind::kVertical) {
    g = control::FieldVerticalAdrc<double>(b0, p == "field_initial" ? control::TuningColumn::kInitial
                                                                     : control::TuningColumn::kOptimised);
  } else {
    g = control::FieldRotationalAdrc<double>(b0);
  }
  g.pd = {Num(s, "p", g.pd.p), Num(s, "i", g.pd.i), Num(s, "d", g.pd.d), Num(s, "n", g.pd.n)};
  g.omega0 = Num(s, "omega0", g.omega0);
  control::AdrcOptions<double> o;
  o.observer_order = static_cast<int>(Num(s, "order", 2));
  return control::Adrc<double>(g, c.sample_time, c.torque_max, o);
}

control::MlpOptions MlpOptionsOf(const ControllerSpec& s, double torque_max) {
  control::MlpOptions m;
  m.learning_rate = Num(s, "learning_rate", m.learning_rate);
  m.momentum = Num(s, "momentum", m.momentum);
  m.hidden = static_cast<int>(Num(s, "hidden", m.hidden));
  m.seed = static_cast<std::uint32_t>(Num(s, "seed", m.seed));
  // The network learns the feedback output, normalised by output_scale. At the full actuator range
  // the untrained network (weights ±0.1) would already command about 6 % of it; 1 % of the range
  // starts it near zero (0.06 % of the limit) and still lets it learn the holding torques.
  m.output_scale = Num(s, "output_scale", 0.01 * torque_max);
  return m;
}

control::LoopShapingController<double> MakeLoopShaping(const ControllerSpec& s, const LoopContext& c) {
  control::LoopShapingParams<double> p =
      s.preset == "prototype"        ? control::PrototypeLoopShaping()
      : s.preset == "prototype_10_2" ? control::PrototypeSimulatedLoopShaping()
      : c.kind == LoopKind::kVertical ? control::FieldVerticalLoopShaping()
                                      : control::FieldRotationalLoopShaping();
  p.wc = Num(s, "wc", p.wc);
  p.m = static_cast<int>(Num(s, "m", p.m));
  p.n = static_cast<int>(Num(s, "n", p.n));
  p.k1 = Num(s, "k1", p.k1);
  p.k2 = Num(s, "k2", p.k2);
  p.u_max = c.torque_max;
  const std::string plant = Str(s, "plant", "design");
  lti::TransferFunction g = plant == "stf1_c1" ? control::PrototypeStf1C1()
                            : plant == "stf1_c2" ? control::PrototypeStf1C2()
                                                 : lti::TransferFunction(lti::Coefficients({1.0}), lti::Coefficients({1.0}));
  if (plant == "design") {
    // The first-principles design plant of (5.31) or (5.35), from the rig model, per N.m of motor
    // torque (the thesis's are per newton at the hook and per N.m at the top drive).
    if (c.kind == LoopKind::kVertical) {
      const auto hoist = DesignHoist(c);
      const model::HookLoad<double> l = hoist.motion().LoadAt(0.0);
      const double per_torque = hoist.motion().hook().lines * hoist.gear_ratio() / l.drum.radius;
      g = lti::TransferFunction(lti::Coefficients({-per_torque}),
                                lti::Coefficients({l.equivalent_mass, c.rig->params.mud_friction}));
    } else {
      const auto string = DesignString(c);
      g = control::RotationalDesignPlant(string.params().ir + string.params().ib, c.rig->params.c_top,
                                         0.0);
    }
  }
  return control::LoopShapingController<double>(p, g, c.sample_time);
}

}  // namespace

ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind kind) {
  ControllerSpec s;
  s.kind = kind;
  s.type = t.Choice("type", {"none", "pi", "cpid", "adrc", "lsc", "fel1", "fel2", "smc", "soft_torque"}, "pi");
  s.label = t.String("label", Upper(s.type));
  s.torque_max = t.Positive("torque_max", 0.0, true);
  s.feedforward = t.Bool("feedforward", true);
  if (s.type == "soft_torque" && kind == LoopKind::kVertical) t.Fail("type", "soft_torque is a top-drive controller");
  const TypeKeys keys = KeysOf(s.type);
  if (!keys.presets.empty()) s.preset = t.Choice("preset", keys.presets, keys.presets.front());
  for (const std::string& k : keys.numbers) {
    if (t.Has(k)) s.numbers[k] = t.Number(k);
  }
  if (s.type == "pi" && !t.Has("kp")) t.Fail({}, "missing required key 'kp'");
  for (const std::string& k : keys.strings) {
    if (!t.Has(k)) continue;
    if (k == "anti_windup") s.strings[k] = t.Choice(k, {"clamping", "back_calculation", "none"}, "clamping");
    if (k == "plant") s.strings[k] = t.Choice(k, {"design", "stf1_c1", "stf1_c2"}, "design");
  }
  if (s.numbers.count("order") && (s.numbers["order"] < 2 || s.numbers["order"] > 8 ||
                                   s.numbers["order"] != static_cast<int>(s.numbers["order"]))) {
    t.Fail("order", "the observer order must be an integer in 2..8");
  }
  return s;
}

AnyLoopController MakeLoopController(const ControllerSpec& s, const LoopContext& c) {
  const double h = c.sample_time, u = c.torque_max;
  if (s.type == "pi") {
    return AnyLoopController(s.label, control::PiController<double>({Num(s, "kp", 0), Num(s, "ki", 0), u}, h));
  }
  if (s.type == "cpid") return InLoopUnits(s.label, MakeCpid(s, c), c);
  if (s.type == "adrc") return AnyLoopController(s.label, MakeAdrc(s, c));
  if (s.type == "fel1" || s.type == "fel2") {
    control::FelOptions f;
    f.u_max = u;
    const control::MlpOptions m = MlpOptionsOf(s, u);
    if (s.type == "fel1") {
      // FEL1 is the CPID plus the network, both in the CPID's units.
      control::FelOptions f1 = f;
      f1.u_max = LoopLimit(c);
      return InLoopUnits(s.label,
                         control::FeedbackErrorLearning<control::Cpid<double>, double>(
                             MakeCpid(s, c), MlpOptionsOf(s, LoopLimit(c)), f1),
                         c);
    }
    return AnyLoopController(s.label, control::FeedbackErrorLearning<control::Adrc<double>, double>(MakeAdrc(s, c), m, f));
  }
  if (s.type == "lsc") return AnyLoopController(s.label, MakeLoopShaping(s, c));
  if (s.type == "smc") {
    const std::string p = s.preset.empty() ? "field" : s.preset;
    const double boundary = Num(s, "boundary_layer", 0.0);
    const double pmin = Num(s, "pipes_min", 0.0), pmax = Num(s, "pipes_max", 300.0);
    if (c.kind == LoopKind::kVertical) {
      control::SmcTuning<double> tune = p == "prototype" ? control::PrototypeSmc<double>()
                                        : p == "field_appendix_b"
                                            ? control::FieldVerticalSmc<double>(control::VerticalSmcSource::kAppendixBOptimised)
                                            : control::FieldVerticalSmc<double>();
      tune.lambda = Num(s, "lambda", tune.lambda);
      tune.eta = Num(s, "eta", tune.eta);
      // f̂ and F from the M range over the pipe counts, as (5.43)–(5.47) derive them.
      const control::SmcUncertainty<double> unc = control::VerticalSmcUncertainty(
          control::EquivalentMassRange(c.rig->params, pmin, pmax), c.rig->params.mud_friction);
      return AnyLoopController(s.label, control::Smc<double>(control::VerticalSmcParams(DesignHoist(c), tune, unc,
                                                                                         boundary), h, u));
    }
    control::SmcTuning<double> tune = control::FieldRotationalSmc<double>();
    tune.lambda = Num(s, "lambda", tune.lambda);
    tune.eta = Num(s, "eta", tune.eta);
    const control::RotationalSmcRanges r = control::RotationalRangesFromRig(
        c.rig->params, std::max(1.0, pmin), std::max(1.0, pmax), c.rig->convention, control::RangePairing::kThesis);
    const control::SmcUncertainty<double> unc = control::RotationalSmcUncertainty(r.a, r.b);
    return AnyLoopController(s.label, control::Smc<double>(control::RotationalSmcParams(DesignString(c), tune, unc,
                                                                                         boundary), h, u));
  }
  if (s.type == "soft_torque") {
    const auto string = DesignString(c);
    const double k = string.params().k, ib = string.params().ib;
    control::SoftTorqueGains<double> g;
    // The tuning rule of control/soft_torque.h: a stiff PI (kp/Ir = 10·ω0, ki = kp·ω0/10), the
    // torque gain that damps the BHA mode with ζ = 1, and the high-pass corner at ω0/10.
    const double w0 = std::sqrt(k / ib);
    g.kp = Num(s, "kp", 10.0 * w0 * string.params().ir);
    g.ki = Num(s, "ki", g.kp * w0 / 10.0);
    g.torque_gain = Num(s, "torque_gain", control::SoftTorqueGain(k, ib, 1.0));
    g.high_pass = Num(s, "high_pass", w0 / 10.0);
    g.top_drive_inertia = string.params().ir;
    g.u_max = u;
    return AnyLoopController(s.label, control::SoftTorqueController<double>(g, h));
  }
  return AnyLoopController();
}

nlohmann::json DesignReport(const ControllerSpec& s, const LoopContext& c) {
  if (s.type != "lsc") return nullptr;
  const control::LoopShapingController<double> lsc = MakeLoopShaping(s, c);
  auto json = [](const lti::StabilityMargins& m) {
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(std::isinf(v) ? "inf" : "none"); };
    return nlohmann::json{{"gain_margin_db", num(m.gain_margin_db)},
                          {"phase_crossover_rad_per_s", num(m.phase_crossover)},
                          {"phase_margin_deg", num(m.phase_margin_deg)},
                          {"gain_crossover_rad_per_s", num(m.gain_crossover)}};
  };
  return {{"controller", s.label},
          {"loop", c.kind == LoopKind::kVertical ? "vertical" : "rotational"},
          {"continuous", json(lsc.Margins())},
          {"sampled", json(lsc.SampledMargins())},
          {"thesis_5_1_3", c.kind == LoopKind::kVertical ? "about 70 dB / 85 deg" : "about 120 dB / 88 deg"}};
}

std::string ControllerHelp() {
  return "  type = \"pi\" | \"cpid\" | \"adrc\" | \"lsc\" | \"fel1\" | \"fel2\" | \"smc\" | \"soft_torque\" | \"none\"\n"
         "  label = \"CPID\"; torque_max = 0 (N.m, 0: the rig's actuator limit);\n"
         "  feedforward = true (drawworks: add the static holding torque of (3.19))\n"
         "  pi: kp, ki = 0\n"
         "  cpid / fel1: preset = \"field\" (Appendix B/C optimised) | \"field_initial\" | \"prototype\" (Table 10.3)\n"
         "        | \"prototype_10_2\"; po io do no (outer) pi ii di ni (inner); anti_windup = \"clamping\" |\n"
         "        \"back_calculation\" | \"none\"\n"
         "  adrc / fel2: preset as cpid; p i d n omega0; b0 (default: -n.RG/(r.M) from the rig model; 1 rotational);\n"
         "        order = 2 (ESO order 2..8, Tables 9.4-9.5)\n"
         "  fel1 / fel2: learning_rate = 0.5, momentum = 1e-4, hidden = 8, seed = 1, output_scale = 1 % of the limit\n"
         "  lsc: preset = \"field\" | \"prototype\" | \"prototype_10_2\"; wc m n k1 k2;\n"
         "        plant = \"design\" (from the rig model) | \"stf1_c1\" | \"stf1_c2\" (10.5)-(10.6)\n"
         "  smc: preset = \"field\" ((5.53)/(5.65)) | \"field_appendix_b\" | \"prototype\"; lambda eta boundary_layer;\n"
         "        pipes_min = 0, pipes_max = 300 (the parameter range that gives f-hat and F)\n"
         "  soft_torque (top drive): kp = 10.w0.Ir, ki = kp.w0/10, torque_gain = 2/sqrt(K.Ib), high_pass = w0/10\n"
         "        (w0 = sqrt(K/Ib), the BHA mode; the rule of control/soft_torque.h)\n";
}

}  // namespace derrick::app
