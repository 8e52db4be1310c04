#pragma once

// Builds the speed-loop controller of a ControllerConfig in any scalar: double for simulation, a
// Jet for tuning. One code path, so a tuned gain set means in `derrick tune` exactly what it means
// when pasted into a simulate job. The double instantiation is compiled once in lib/src/loop; the
// Jet one only where a closed loop is differentiated (the tuning residual of derrick::solvers).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "derrick/control/adrc.h"
#include "derrick/control/controller_presets.h"
#include "derrick/control/cpid.h"
#include "derrick/control/feedback_error_learning.h"
#include "derrick/control/loop_shaping.h"
#include "derrick/control/pi_controller.h"
#include "derrick/control/smc.h"
#include "derrick/control/soft_torque.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_string.h"
#include "derrick/loop/controller_config.h"
#include "derrick/loop/loop_controller.h"
#include "derrick/model/rig_config.h"

namespace derrick::loop {

/// Where a controller's numbers come from: the job's keys and the preset, with the tuned keys
/// replaced by the optimiser's current values (in T, so the simulation carries their derivatives).
template <typename T>
class GainValues final {
 public:
  explicit GainValues(const ControllerConfig& spec) : spec_(spec) {}
  GainValues(const ControllerConfig& spec, const std::vector<std::string>& tuned_names, const T* tuned_values)
      : spec_(spec), names_(&tuned_names), values_(tuned_values) {}

  /// A tunable number: the tuned value, else the job's, else `fallback` (the preset's).
  T operator()(const std::string& key, double fallback) const {
    if (names_) {
      const auto it = std::find(names_->begin(), names_->end(), key);
      if (it != names_->end()) return values_[it - names_->begin()];
    }
    return T(Fixed(key, fallback));
  }
  /// A number that is never tuned (orders, seeds, ranges).
  double Fixed(const std::string& key, double fallback) const {
    const auto it = spec_.numbers.find(key);
    return it == spec_.numbers.end() ? fallback : it->second;
  }
  std::string String(const std::string& key, const std::string& fallback) const {
    const auto it = spec_.strings.find(key);
    return it == spec_.strings.end() ? fallback : it->second;
  }
  const ControllerConfig& spec() const { return spec_; }

 private:
  const ControllerConfig& spec_;
  const std::vector<std::string>* names_ = nullptr;
  const T* values_ = nullptr;
};

/// The thesis's vertical controllers act on the hook force uv = (n/r)·τD of (5.41), so Appendix B's
/// PID gains are in newtons per m/s. This adapter runs such a controller in force units on the
/// motor-torque loop: the measured torque goes in as a force, the force comes out as a torque,
/// τM = uv·r/(n·RG) at x = 0 (the drum radius changes by one layer over a trip, a few per cent).
template <class Controller, typename T>
class HookForceLoop final {
 public:
  HookForceLoop(Controller c, double torque_per_force) : c_(std::move(c)), k_(torque_per_force) {}
  T Update(control::LoopInput<T> in) {
    in.actuator_torque /= k_;
    return c_.Update(in) * k_;
  }
  void Reset() { c_.Reset(); }
  const Controller& inner() const { return c_; }

 private:
  Controller c_;
  double k_;
};

inline model::HoistPlant<double> DesignHoist(const LoopContext& c) {
  return model::MakeHoistPlant<double>(c.rig->params, c.rig->pipes);
}

inline double TorquePerHookForce(const LoopContext& c) {
  const auto hoist = DesignHoist(c);
  return control::SmcTorquePerHookForce(hoist.motion().LoadAt(0.0).drum.radius, c.rig->params.lines, c.rig->params.rg);
}

/// The limit of a controller that works in the units of its loop: N at the hook, N.m at the top drive.
inline double LoopLimit(const LoopContext& c) {
  return c.kind == LoopKind::kVertical ? c.torque_max / TorquePerHookForce(c) : c.torque_max;
}

inline model::TorsionalString<double> DesignString(const LoopContext& c) {
  return model::MakeTorsionalString<double>(c.rig->params, model::StringOptionsFor(*c.rig, std::max(2, c.sections)));
}

inline control::AntiWindupMode AntiWindupOf(const std::string& a) {
  if (a == "back_calculation") return control::AntiWindupMode::kBackCalculation;
  if (a == "none") return control::AntiWindupMode::kNone;
  return control::AntiWindupMode::kClamping;
}

template <typename T>
control::CpidGains<T> CpidGainsOf(const GainValues<T>& v, LoopKind kind) {
  const std::string& preset = v.spec().preset;
  const std::string p = preset.empty() ? "field" : preset;
  control::CpidGains<double> g;
  if (p == "prototype") g = control::PrototypeCpid<double>();
  else if (p == "prototype_10_2") g = control::PrototypeCpid<double>(control::PrototypeTuning::kTable10_2Optimised);
  else {
    const auto col = p == "field_initial" ? control::TuningColumn::kInitial : control::TuningColumn::kOptimised;
    g = kind == LoopKind::kVertical ? control::FieldVerticalCpid<double>(col) : control::FieldRotationalCpid<double>(col);
  }
  return {{v("po", g.outer.p), v("io", g.outer.i), v("do", g.outer.d), v("no", g.outer.n)},
          {v("pi", g.inner.p), v("ii", g.inner.i), v("di", g.inner.d), v("ni", g.inner.n)}};
}

template <typename T>
control::Cpid<T> MakeCpid(const GainValues<T>& v, const LoopContext& c) {
  const control::AntiWindupMode aw = AntiWindupOf(v.String("anti_windup", "clamping"));
  const control::CpidOptions<T> o =
      c.kind == LoopKind::kVertical ? control::VerticalCpidOptions<T>(aw) : control::RotationalCpidOptions<T>(aw);
  return control::Cpid<T>(CpidGainsOf(v, c.kind), c.sample_time, T(LoopLimit(c)), o);
}

// Wraps a controller that works in the loop's thesis units into the motor-torque loop.
template <typename T, class Controller>
BasicLoopController<T> InLoopUnits(const std::string& label, Controller controller, const LoopContext& c) {
  if (c.kind == LoopKind::kVertical) {
    return BasicLoopController<T>(label, HookForceLoop<Controller, T>(std::move(controller), TorquePerHookForce(c)));
  }
  return BasicLoopController<T>(label, std::move(controller));
}

template <typename T>
control::Adrc<T> MakeAdrc(const GainValues<T>& v, const LoopContext& c) {
  const std::string p = v.spec().preset.empty() ? "field" : v.spec().preset;
  // b0: vertical from the rig model at its pipe count, −n·RG/(r·M) of (5.2); rotational 1 as the
  // preset has it, because Appendix C's gains are torque-scale and limit-cycle with b0 = 1/Ir (5.18).
  const T b0 = v("b0", c.kind == LoopKind::kVertical ? control::VerticalInputGain(DesignHoist(c)) : 1.0);
  const double b0_value = ValueOf(b0);
  control::AdrcGains<double> g;
  if (p == "prototype") g = control::PrototypeAdrc<double>(b0_value);
  else if (p == "prototype_10_2") g = control::PrototypeAdrc<double>(b0_value, control::PrototypeTuning::kTable10_2Optimised);
  else if (c.kind == LoopKind::kVertical) {
    g = control::FieldVerticalAdrc<double>(b0_value, p == "field_initial" ? control::TuningColumn::kInitial
                                                                           : control::TuningColumn::kOptimised);
  } else {
    g = control::FieldRotationalAdrc<double>(b0_value);
  }
  control::AdrcGains<T> gt;
  gt.pd = {v("p", g.pd.p), v("i", g.pd.i), v("d", g.pd.d), v("n", g.pd.n)};
  gt.omega0 = v("omega0", g.omega0);
  gt.b0 = b0;
  control::AdrcOptions<T> o;
  o.observer_order = static_cast<int>(v.Fixed("order", 2));
  return control::Adrc<T>(gt, c.sample_time, T(c.torque_max), o);
}

inline control::MlpOptions MlpOptionsOf(const ControllerConfig& s, double torque_max) {
  const GainValues<double> v(s);
  control::MlpOptions m;
  m.learning_rate = v.Fixed("learning_rate", m.learning_rate);
  m.momentum = v.Fixed("momentum", m.momentum);
  m.hidden = static_cast<int>(v.Fixed("hidden", m.hidden));
  m.seed = static_cast<std::uint32_t>(v.Fixed("seed", m.seed));
  // The network learns the feedback output, normalised by output_scale. At the full actuator range
  // the untrained network (weights ±0.1) would already command about 6 % of it; 1 % of the range
  // starts it near zero (0.06 % of the limit) and still lets it learn the holding torques.
  m.output_scale = v.Fixed("output_scale", 0.01 * torque_max);
  return m;
}

/// The design plant of the loop-shaping controller: the identified prototype models (10.5)–(10.6),
/// or the first-principles plant of (5.31) or (5.35) from the rig model, per N·m of motor torque
/// (the thesis's are per newton at the hook and per N·m at the top drive).
lti::TransferFunction LoopShapingPlant(const ControllerConfig& s, const LoopContext& c);

template <typename T>
control::LoopShapingController<T> MakeLoopShaping(const GainValues<T>& v, const LoopContext& c) {
  const std::string& preset = v.spec().preset;
  const control::LoopShapingParams<double> d = preset == "prototype"        ? control::PrototypeLoopShaping()
                                               : preset == "prototype_10_2" ? control::PrototypeSimulatedLoopShaping()
                                               : c.kind == LoopKind::kVertical ? control::FieldVerticalLoopShaping()
                                                                               : control::FieldRotationalLoopShaping();
  control::LoopShapingParams<T> p;
  p.wc = v("wc", d.wc);
  p.m = static_cast<int>(v.Fixed("m", d.m));
  p.n = static_cast<int>(v.Fixed("n", d.n));
  p.k1 = v("k1", d.k1);
  p.k2 = v("k2", d.k2);
  p.u_max = T(c.torque_max);
  p.anti_windup = d.anti_windup;
  return control::LoopShapingController<T>(p, LoopShapingPlant(v.spec(), c), c.sample_time);
}

template <typename T>
control::Smc<T> MakeSmc(const GainValues<T>& v, const LoopContext& c) {
  const std::string p = v.spec().preset.empty() ? "field" : v.spec().preset;
  const T boundary = v("boundary_layer", 0.0);
  const double pmin = v.Fixed("pipes_min", 0.0), pmax = v.Fixed("pipes_max", 300.0);
  if (c.kind == LoopKind::kVertical) {
    const control::SmcTuning<double> d =
        p == "prototype"          ? control::PrototypeSmc<double>()
        : p == "field_appendix_b" ? control::FieldVerticalSmc<double>(control::VerticalSmcSource::kAppendixBOptimised)
                                  : control::FieldVerticalSmc<double>();
    const control::SmcTuning<T> tune{v("lambda", d.lambda), v("eta", d.eta), d.switching};
    // f̂ and F from the M range over the pipe counts, as (5.43)–(5.47) derive them.
    const control::SmcUncertainty<double> unc = control::VerticalSmcUncertainty(
        control::EquivalentMassRange(c.rig->params, pmin, pmax), c.rig->params.mud_friction);
    const auto hoist = model::MakeHoistPlant<T>(c.rig->params, c.rig->pipes);
    return control::Smc<T>(control::VerticalSmcParams(hoist, tune, control::CastUncertainty<T>(unc), boundary),
                           c.sample_time, T(c.torque_max));
  }
  const control::SmcTuning<double> d = control::FieldRotationalSmc<double>();
  const control::SmcTuning<T> tune{v("lambda", d.lambda), v("eta", d.eta), d.switching};
  const control::RotationalSmcRanges r = control::RotationalRangesFromRig(
      c.rig->params, std::max(1.0, pmin), std::max(1.0, pmax), c.rig->convention, control::RangePairing::kThesis);
  const control::SmcUncertainty<double> unc = control::RotationalSmcUncertainty(r.a, r.b);
  const auto string =
      model::MakeTorsionalString<T>(c.rig->params, model::StringOptionsFor(*c.rig, std::max(2, c.sections)));
  return control::Smc<T>(control::RotationalSmcParams(string, tune, control::CastUncertainty<T>(unc), boundary),
                         c.sample_time, T(c.torque_max));
}

template <typename T>
control::SoftTorqueController<T> MakeSoftTorque(const GainValues<T>& v, const LoopContext& c) {
  const auto string = DesignString(c);
  const double k = string.params().k, ib = string.params().ib;
  // The tuning rule of control/soft_torque.h: a stiff PI (kp/Ir = 10·ω0, ki = kp·ω0/10), the
  // torque gain that damps the BHA mode with ζ = 1, and the high-pass corner at ω0/10.
  const double w0 = std::sqrt(k / ib);
  control::SoftTorqueGains<T> g;
  g.kp = v("kp", 10.0 * w0 * string.params().ir);
  g.ki = v("ki", ValueOf(g.kp) * w0 / 10.0);
  g.torque_gain = v("torque_gain", control::SoftTorqueGain(k, ib, 1.0));
  g.high_pass = v("high_pass", w0 / 10.0);
  g.top_drive_inertia = T(string.params().ir);
  g.u_max = T(c.torque_max);
  return control::SoftTorqueController<T>(g, c.sample_time);
}

/// FEL1 (5.1.5): the CPID plus the network, both in the CPID's units (hook force on the drawworks).
template <typename T>
control::FeedbackErrorLearning<control::Cpid<T>, T> MakeFel1(const GainValues<T>& v, const LoopContext& c) {
  control::FelOptions f;
  f.u_max = LoopLimit(c);
  return control::FeedbackErrorLearning<control::Cpid<T>, T>(MakeCpid(v, c), MlpOptionsOf(v.spec(), LoopLimit(c)), f);
}

/// FEL2 (5.1.5): the ADRC plus the network, in motor torque.
template <typename T>
control::FeedbackErrorLearning<control::Adrc<T>, T> MakeFel2(const GainValues<T>& v, const LoopContext& c) {
  control::FelOptions f;
  f.u_max = c.torque_max;
  return control::FeedbackErrorLearning<control::Adrc<T>, T>(MakeAdrc(v, c), MlpOptionsOf(v.spec(), c.torque_max), f);
}

/// The controller of `spec` for the loop `c`, with its numbers from `v`. An empty controller for
/// type "none". Throws InputError if it cannot be built (e.g. an unstable design).
template <typename T>
BasicLoopController<T> MakeController(const GainValues<T>& v, const LoopContext& c) {
  const ControllerConfig& s = v.spec();
  const double h = c.sample_time, u = c.torque_max;
  if (s.type == "pi") return BasicLoopController<T>(s.label, control::PiController<T>({v("kp", 0), v("ki", 0), T(u)}, h));
  if (s.type == "cpid") return InLoopUnits<T>(s.label, MakeCpid(v, c), c);
  if (s.type == "adrc") return BasicLoopController<T>(s.label, MakeAdrc(v, c));
  if (s.type == "fel1") return InLoopUnits<T>(s.label, MakeFel1(v, c), c);
  if (s.type == "fel2") return BasicLoopController<T>(s.label, MakeFel2(v, c));
  if (s.type == "lsc") return BasicLoopController<T>(s.label, MakeLoopShaping(v, c));
  if (s.type == "smc") return BasicLoopController<T>(s.label, MakeSmc(v, c));
  if (s.type == "soft_torque") return BasicLoopController<T>(s.label, MakeSoftTorque(v, c));
  return BasicLoopController<T>();
}

static_assert(control::LoopController<BasicLoopController<double>, double>);
static_assert(control::LoopController<HookForceLoop<control::Cpid<double>, double>, double>);
static_assert(control::LoopController<control::FeedbackErrorLearning<control::Cpid<double>, double>, double>);
static_assert(control::LoopController<control::FeedbackErrorLearning<control::Adrc<double>, double>, double>);

extern template BasicLoopController<double> MakeController(const GainValues<double>&, const LoopContext&);

}  // namespace derrick::loop
