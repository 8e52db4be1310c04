#include "job/controller_spec.h"

#include <algorithm>
#include <optional>
#include <cctype>
#include <cmath>
#include <fstream>

#include "derrick/input_error.h"
#include "derrick/text_excerpt.h"
#include "derrick/io/text.h"
#include "derrick/number_format.h"
#include "job/model_json.h"
#include "derrick/loop/controller_factory.h"

namespace derrick::app {
namespace {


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
  if (type == "lsc") {
    return {{"wc", "m", "n", "k1", "k2"}, {"plant", "plant_file", "plant_model"}, {"field", "prototype", "prototype_10_2"}};
  }
  if (type == "smc") {
    return {{"lambda", "eta", "boundary_layer", "pipes_min", "pipes_max"}, {}, {"field", "field_appendix_b", "prototype"}};
  }
  if (type == "soft_torque") return {{"kp", "ki", "torque_gain", "high_pass"}, {}, {}};
  return {};
}

// [...schedule]: the gains at the rig's pipe count, interpolated linearly between the operating
// points a scheduled tune wrote (exact at each of them), and refused outside their range.
void ReadSchedule(const JobTable& t, const std::vector<std::string>& tunable, const RigSpec* rig, ControllerSpec& s) {
  const auto schedule = t.OptionalTable("schedule");
  if (!schedule) return;
  if (!rig) {
    schedule->Fail({}, "a gain schedule is run by simulate at its rig's pipe count; a tune's [controller] takes gains");
  }
  const std::vector<double> pipes = schedule->Numbers("pipes");
  if (pipes.size() < 2) schedule->Fail("pipes", "a schedule needs at least two operating points");
  for (size_t i = 1; i < pipes.size(); ++i) {
    if (!(pipes[i] > pipes[i - 1])) schedule->Fail("pipes", "must be strictly increasing");
  }
  const double p = rig->pipes;
  if (p < pipes.front() || p > pipes.back()) {
    schedule->Fail("pipes", "the rig's pipes = " + FormatNumber(p, 6) + " is outside the schedule's range [" +
                                FormatNumber(pipes.front(), 6) + ", " + FormatNumber(pipes.back(), 6) + "]");
  }
  size_t i = 0;
  while (i + 2 < pipes.size() && p > pipes[i + 1]) ++i;
  const double w = (p - pipes[i]) / (pipes[i + 1] - pipes[i]);
  for (const std::string& key : schedule->Keys()) {
    if (key == "pipes") continue;
    if (std::find(tunable.begin(), tunable.end(), key) == tunable.end()) {
      schedule->Fail(key, "is not a gain of a '" + s.type + "' controller");
    }
    if (t.Has(key)) schedule->Fail(key, "is both a fixed gain of the controller and scheduled");
    const std::vector<double> v = schedule->Numbers(key);
    if (v.size() != pipes.size()) schedule->Fail(key, "needs one value per operating point in pipes");
    s.numbers[key] = w == 0.0 ? v[i] : (w == 1.0 ? v[i + 1] : (1.0 - w) * v[i] + w * v[i + 1]);
  }
}

}  // namespace

ControllerSpec ReadControllerSpec(const JobTable& t, LoopKind kind, const RigSpec* scheduled_on) {
  ControllerSpec s;
  s.kind = kind;
  s.type = t.Choice("type", {"none", "pi", "cpid", "adrc", "lsc", "fel1", "fel2", "smc", "soft_torque"}, "pi");
  s.label = t.String("label", io::ToUpper(s.type));
  s.torque_max = t.Positive("torque_max", 0.0, true);
  s.feedforward = t.Bool("feedforward", true);
  if (s.type == "soft_torque" && kind == LoopKind::kVertical) t.Fail("type", "soft_torque is a top-drive controller");
  const TypeKeys keys = KeysOf(s.type);
  if (!keys.presets.empty()) s.preset = t.Choice("preset", keys.presets, keys.presets.front());
  for (const std::string& k : keys.numbers) {
    if (t.Has(k)) s.numbers[k] = t.Number(k);
  }
  ReadSchedule(t, TunableKeys(s.type), scheduled_on, s);
  if (s.type == "pi" && !s.numbers.count("kp")) t.Fail({}, "missing required key 'kp'");
  for (const std::string& k : keys.strings) {
    if (!t.Has(k)) continue;
    if (k == "anti_windup") s.strings[k] = t.Choice(k, {"clamping", "back_calculation", "none"}, "clamping");
    if (k == "plant") s.strings[k] = t.Choice(k, {"design", "stf1_c1", "stf1_c2", "file"}, "design");
    if (k == "plant_model") s.strings[k] = t.String(k);
    if (k == "plant_file") s.strings[k] = t.InputFile(k).string();
  }
  // Table 10.1's STF models are the prototype hoist's, from a torque to the hook speed.
  if (kind == LoopKind::kRotational && s.strings.count("plant") && s.strings["plant"].rfind("stf", 0) == 0) {
    t.Fail("plant", "'" + s.strings["plant"] + "' is a model of the prototype's hoist (Table 10.1), not of a top drive");
  }
  if (s.strings.count("plant") && s.strings["plant"] == "file") {
    if (!s.strings.count("plant_file") || !s.strings.count("plant_model")) {
      t.Fail("plant", "plant = \"file\" needs plant_file (a models.json of derrick identify) and plant_model");
    }
    // Load it now, so that a missing file or model fails when the job is read, at the key that
    // names it (the file's own message alone named no place in the job).
    try {
      s.design_plant = ContinuousModelFromFile(s.strings["plant_file"], s.strings["plant_model"], kind);
    } catch (const InputError& e) {
      const std::string what = e.what();
      t.Fail(e.key() == "model" ? "plant_model" : "plant_file", what);
    }
  } else {
    // The design plant is derrick's own (or a thesis STF): a models.json given too was ignored.
    for (const char* k : {"plant_file", "plant_model"}) {
      if (s.strings.count(k)) t.Fail(k, "is read only with plant = \"file\"; the design plant here is " +
                                         (s.strings.count("plant") ? "'" + s.strings["plant"] + "'" : std::string("the default 'design'")));
    }
  }
  CheckControllerValues(s, [&t](const std::string& key, const std::string& message) { t.Fail(key, message); });
  return s;
}

void CheckControllerValues(const ControllerSpec& s,
                           const std::function<void(const std::string& key, const std::string& message)>& fail) {
  static const std::vector<std::string> kTypes = {"none", "pi", "cpid", "adrc", "lsc", "fel1", "fel2", "smc", "soft_torque"};
  if (std::find(kTypes.begin(), kTypes.end(), s.type) == kTypes.end()) {
    fail("type", "'" + Excerpt(s.type) + "' is not a controller type (pi, cpid, adrc, lsc, fel1, fel2, smc, soft_torque, none)");
  }
  const TypeKeys keys = KeysOf(s.type);
  auto known = [](const std::vector<std::string>& list, const std::string& k) {
    return std::find(list.begin(), list.end(), k) != list.end();
  };
  if (!s.preset.empty() && !known(keys.presets, s.preset)) fail("preset", "'" + Excerpt(s.preset) + "' is not a preset of a " + s.type);
  for (const auto& [k, v] : s.numbers) {
    if (!known(keys.numbers, k)) fail(k, "is not a number of a " + s.type + " controller");
    if (!std::isfinite(v)) fail(k, "must be finite");
  }
  for (const auto& [k, v] : s.strings) {
    if (!known(keys.strings, k)) fail(k, "is not a string option of a " + s.type + " controller");
  }
  auto whole_in = [&](const char* k, double lo, double hi, const std::string& what) {
    const auto it = s.numbers.find(k);
    if (it != s.numbers.end() && (it->second < lo || it->second > hi || it->second != std::floor(it->second))) fail(k, what);
  };
  whole_in("order", 2, 8, "the observer order must be an integer in 2..8");
  // A derivative filter of no bandwidth with a derivative gain: the controller's own check named
  // its class (FilteredPid) at the table, not the key.
  const bool pid_based = s.type == "cpid" || s.type == "fel1", adrc_based = s.type == "adrc" || s.type == "fel2";
  for (const auto& [d, n] : pid_based ? std::vector<std::pair<const char*, const char*>>{{"do", "no"}, {"di", "ni"}}
                            : adrc_based ? std::vector<std::pair<const char*, const char*>>{{"d", "n"}}
                                         : std::vector<std::pair<const char*, const char*>>{}) {
    const auto filter = s.numbers.find(n), gain = s.numbers.find(d);
    if (filter != s.numbers.end() && !(filter->second > 0.0) && !(gain != s.numbers.end() && gain->second == 0.0)) {
      fail(n, "is the derivative filter's bandwidth N (rad/s): expected > 0 while the derivative gain " + std::string(d) +
                  " is not 0");
    }
  }
  if (s.type == "lsc") {
    // The loop shape's orders (5.33): 1.5 was truncated to 1 without a word.
    whole_in("m", 0, 4, "the loop shape's order m must be an integer in 0 ... 4 (5.33)");
    whole_in("n", 0, 4, "the loop shape's order n must be an integer in 0 ... 4 (5.33)");
  }
  // The network's learning law and the ESO's input gain: the controllers' own checks named their
  // classes (MLP, Adrc) and were blamed on the first scenario, not on the key.
  const auto number = [&](const char* k) {
    const auto it = s.numbers.find(k);
    return it == s.numbers.end() ? std::optional<double>() : std::optional<double>(it->second);
  };
  if (const auto rate = number("learning_rate"); rate && !(*rate >= 0.0)) {
    fail("learning_rate", "the network's learning rate must be >= 0 (0: it does not learn)");
  }
  if (const auto m = number("momentum"); m && !(*m >= 0.0 && *m < 1.0)) {
    fail("momentum", "the network's momentum must be in 0 <= momentum < 1");
  }
  if (const auto scale = number("output_scale"); scale && !(*scale > 0.0)) fail("output_scale", "the network's output scale must be > 0");
  if (const auto b0 = number("b0"); b0 && *b0 == 0.0) fail("b0", "the ESO's input gain b0 must be nonzero (its sign is the plant's)");
  // The network's weights and their updates are held per sample; beyond a few thousand neurons
  // a run's memory and time grow without a better fit (the thesis's network has 8).
  whole_in("hidden", 1, 4096, "the network's hidden neurons must be an integer in 1 ... 4096 (the thesis: 8)");
}

lti::TransferFunction ContinuousModelFromFile(const std::string& path, const std::string& model, LoopKind kind) {
  // The checks of a [plant] type = "identified" (ReadSpeedModel): the entry validated as a whole,
  // its continuous copy the conversion of its discrete model, the loop's units (a dead time is
  // left to the design, which shapes the rational part, as before). The design plant read the copy alone: a V -> V model, a hook-speed model for the top drive and an
  // edited copy were all taken.
  const ContinuousTransferFunction tf = ReadSpeedModel(path, model, kind == LoopKind::kRotational, /*design_only=*/true);
  return lti::TransferFunction(Eigen::Map<const Eigen::VectorXd>(tf.numerator.data(), static_cast<Eigen::Index>(tf.numerator.size())),
                               Eigen::Map<const Eigen::VectorXd>(tf.denominator.data(), static_cast<Eigen::Index>(tf.denominator.size())));
}

std::vector<std::string> TunableKeys(const std::string& type) {
  // Structural numbers (orders, network size, seeds, the SMC's parameter range) are not gains.
  static const std::vector<std::string> kStructural = {"order", "hidden", "seed", "pipes_min", "pipes_max",
                                                       "learning_rate", "momentum", "output_scale"};
  std::vector<std::string> keys;
  for (const std::string& k : KeysOf(type).numbers) {
    if (std::find(kStructural.begin(), kStructural.end(), k) != kStructural.end()) continue;
    if (type == "lsc" && (k == "m" || k == "n")) continue;  // the loop shape's integer orders
    keys.push_back(k);
  }
  return keys;
}

nlohmann::json DesignReport(const ControllerSpec& s, const LoopContext& c) {
  if (s.type != "lsc") return nullptr;
  const control::LoopShapingController<double> lsc = loop::MakeLoopShaping(loop::GainValues<double>(s), c);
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
         "  Gain units (SI; e = the speed error, m/s on the drawworks, rad/s on the top drive; PID form P + I/s + D.N.s/(s+N)):\n"
         "    P: output per e, I: output per e per s, D: output per e times s, N: rad/s (the derivative filter)\n"
         "  pi: kp (N.m per e), ki = 0 (N.m per e per s)\n"
         "  cpid / fel1: preset = \"field\" (Appendix B/C optimised) | \"field_initial\" | \"prototype\" (Table 10.3)\n"
         "        | \"prototype_10_2\"; po io do no (outer: e -> an acceleration set-point, m/s2 or rad/s2 per e)\n"
         "        pi ii di ni (inner: the acceleration error -> N.m); anti_windup = \"clamping\" |\n"
         "        \"back_calculation\" | \"none\"\n"
         "  adrc / fel2: preset as cpid; p i d n (N.m per e, as P I D N above) omega0 (rad/s, the observer bandwidth);\n"
         "        b0 (1/(kg.m) vertical: default -n.RG/(r.M) from the rig model; 1 rotational);\n"
         "        order = 2 (ESO order 2..8, Tables 9.4-9.5)\n"
         "  fel1 / fel2: learning_rate = 0.5, momentum = 1e-4, hidden = 8, seed = 1, output_scale = 1 % of the limit\n"
         "  lsc: preset = \"field\" | \"prototype\" | \"prototype_10_2\"; wc (rad/s, the crossover) m n (orders) k1 k2 (1);\n"
         "        plant = \"design\" (from the rig model) | \"stf1_c1\" | \"stf1_c2\" (10.5)-(10.6) | \"file\" with\n"
         "        plant_file (a models.json of derrick identify) and plant_model (its OE model's name)\n"
         "  smc: preset = \"field\" ((5.53)/(5.65)) | \"field_appendix_b\" | \"prototype\"; lambda (1/s) eta (N.m)\n"
         "        boundary_layer (e units);\n"
         "        pipes_min = 0, pipes_max = 300 (the parameter range that gives f-hat and F)\n"
         "  soft_torque (top drive): kp = 10.w0.Ir, ki = kp.w0/10, torque_gain = 2/sqrt(K.Ib), high_pass = w0/10\n"
         "        (w0 = sqrt(K/Ib), the BHA mode; the rule of control/soft_torque.h)\n"
         "  [<controller>.schedule] pipes = [0, 100, 200], <gain> = [..] per point (simulate): a gain schedule, as a\n"
         "        scheduled tune writes it, interpolated linearly at the rig's pipes (exact at each point)\n";
}

}  // namespace derrick::app
