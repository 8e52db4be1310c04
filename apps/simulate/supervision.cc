#include "simulate/supervision.h"

#include <cmath>
#include <optional>

#include "derrick/control/autonomous_drilling.h"
#include "derrick/control/reference_shaping.h"
#include "derrick/control/wob_limiter.h"
#include "derrick/input_error.h"
#include "derrick/model/hook.h"
#include "derrick/supervisor/joystick.h"
#include "derrick/supervisor/operation_modes.h"
#include "derrick/supervisor/travel_stations.h"
#include "derrick/units/units.h"

namespace derrick::app {
namespace {

supervisor::OperationMode ModeOf(const std::string& m) {
  using supervisor::OperationMode;
  if (m == "TPC") return OperationMode::kTpc;
  if (m == "TVC") return OperationMode::kTvc;
  if (m == "DVC") return OperationMode::kDvc;
  if (m == "RVC") return OperationMode::kRvc;
  if (m == "BRVC") return OperationMode::kBrvc;
  return OperationMode::kIdle;
}

template <class State>
nlohmann::json LogJson(const char* machine, const supervisor::TransitionLog<State>& log) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : log.entries()) {
    out.push_back({{"machine", machine},
                   {"time_s", e.time},
                   {"from", std::string(supervisor::ToString(e.from))},
                   {"to", std::string(supervisor::ToString(e.to))},
                   {"cause", std::string(e.cause)}});
  }
  return out;
}

}  // namespace

SupervisionSpec ReadSupervisionSpec(const JobTable& root, bool prototype) {
  SupervisionSpec s;
  const auto t = root.OptionalTable("supervisor");
  if (!t) return s;
  s.enabled = true;
  s.stations = t->Choice("stations", {"field", "prototype", "none"}, prototype ? "prototype" : "field");
  s.vsl_max = t->Quantity("vsl_max", "m/s", (prototype ? 8.0 : 120.0) * units::kFeetPerMinute);
  s.shaper_wn = t->Positive("shaping_wn", 100.0);
  s.shaper_zeta = t->Positive("shaping_zeta", 1.0);
  s.rotary_shaper_wn = t->Positive("rotary_shaping_wn", 20.0, true);
  s.dwt = t->Quantity("dwt", "s", prototype ? supervisor::kPrototypeDrawworksWaitTime
                                            : supervisor::kFieldDrawworksWaitTime);
  if (s.dwt < 0) t->Fail("dwt", "must be >= 0");
  s.forward_hoists = t->Bool("forward_hoists", false);
  for (const JobTable& m : t->TableArray("mode")) {
    SupervisionSpec::ModeChange c{m.Positive("time", std::nullopt, true),
                                  m.Choice("mode", {"idle", "TPC", "TVC", "DVC", "RVC", "BRVC"}, "TVC")};
    if (!s.modes.empty() && c.time < s.modes.back().time) m.Fail("time", "mode changes must be in time order");
    s.modes.push_back(c);
  }
  if (s.modes.empty()) s.modes.push_back({0.0, "TVC"});
  s.wob_limiter = t->Choice("wob_limiter", {"none", "rop", "rpm", "rpm_then_rop"}, "none");
  s.wob_max = t->Quantity("wob_max", "N", s.wob_max);
  s.omega_max = t->Quantity("omega_max", "rad/s", s.omega_max);
  s.wob_limiter_gain = t->Positive("wob_limiter_gain", 1.0);
  if (s.wob_limiter_gain >= 2.0) t->Fail("wob_limiter_gain", "must be in (0, 2)");
  s.wob_limiter_as_printed = t->Bool("wob_limiter_as_printed", false);
  s.autonomous = t->Choice("autonomous", {"none", "rop", "wob1", "wob2"}, "none");
  s.wob_setpoint = t->Quantity("wob_setpoint", "N", s.wob_setpoint);
  if (s.autonomous != "none" && s.wob_limiter != "none") {
    t->Fail("autonomous", "choose either an autonomous mode or a WOB limiter");
  }
  return s;
}

std::string SupervisionHelp() {
  return "[supervisor]   the operator chain of chapters 4-6 in front of the speed loops (hoist and drilling plants)\n"
         "  stations = \"field\" | \"prototype\" | \"none\"   TTL/TTS/DTS/DTL of parameters.md\n"
         "  vsl_max = \"120 ft/min\" (prototype 8 ft/min)   (5.68), scaled by Ws0/Ws\n"
         "  shaping_wn = 100, shaping_zeta = 1            (5.69)-(5.72) hook-speed profile\n"
         "  rotary_shaping_wn = 20 (0 = none)             top-drive reference shaping\n"
         "  dwt = 0.1 s (prototype 0.02 s)                drawworks wait time at drilling initiation\n"
         "  forward_hoists = false                        joystick direction\n"
         "  [[supervisor.mode]] time = 0, mode = \"TVC\"    operator's mode requests: idle TPC TVC DVC RVC BRVC\n"
         "  wob_limiter = \"none\" | \"rop\" | \"rpm\" | \"rpm_then_rop\", wob_max = \"650 lbf\", omega_max = \"220 rpm\",\n"
         "    wob_limiter_gain = 1 (incremental form; about h/tau when W lags), wob_limiter_as_printed = false\n"
         "  autonomous = \"none\" | \"rop\" | \"wob1\" | \"wob2\", wob_setpoint = \"50 lbf\"   (8.1), (8.2)\n"
         "  operator channels in [scenario]: joystick [1], dead_man [1], override [1], position_reference [m],\n"
         "  rop_reference [m/s], rpm_reference [rad/s]\n";
}

struct Supervision::Impl {
  const SupervisionSpec& spec;
  double h;
  double weight_scale;
  double bit_radius, xi;
  supervisor::Joystick joystick;
  std::optional<supervisor::TravelStations> stations;
  supervisor::OperationModes modes;
  control::SecondOrderShaper<double> hook_shaper;
  std::optional<control::SecondOrderShaper<double>> rotary_shaper;
  control::RopWobLimiter<double> rop_limiter;
  control::RotarySpeedWobLimiter<double> rpm_limiter;
  control::CombinedWobLimiter<double> combined_limiter;
  size_t next_mode = 0;
  supervisor::OperationMode requested = supervisor::OperationMode::kIdle;

  static supervisor::JoystickParams JoystickParamsFor(const SupervisionSpec& s) {
    supervisor::JoystickParams p;
    p.vsl_max = s.vsl_max;
    p.forward_hoists = s.forward_hoists;
    return p;
  }
  static control::WobLimiterOptions LimiterOptions(const SupervisionSpec& s) {
    control::WobLimiterOptions o;
    o.wob_max = s.wob_max;
    o.omega_max = s.omega_max;
    o.gain = s.wob_limiter_gain;
    o.form = s.wob_limiter_as_printed ? control::WobLimitForm::kAsPrinted : control::WobLimitForm::kIncremental;
    return o;
  }

  Impl(const SupervisionSpec& s, const RigSpec& rig, double x0, double sample_time)
      : spec(s),
        h(sample_time),
        joystick(JoystickParamsFor(s)),
        modes(supervisor::OperationModesParams{.dwt = s.dwt, .prototype = rig.params.name == "prototype"}),
        hook_shaper(s.shaper_wn, s.shaper_zeta, sample_time),
        rop_limiter(LimiterOptions(s)),
        rpm_limiter(LimiterOptions(s)),
        combined_limiter(LimiterOptions(s)) {
    const model::HookParams<double> hook = model::MakeHookParams<double>(rig.params, rig.pipes);
    const double ws = (hook.m_pipes + hook.m_top + rig.params.m_cable0) * hook.g * hook.buoyancy;
    weight_scale = control::NoPipeSubmergedWeight(rig.params) / ws;
    bit_radius = rig.params.bit_radius;
    xi = rig.params.xi;
    if (s.stations != "none") {
      supervisor::TravelStationsParams p =
          s.stations == "field" ? supervisor::FieldTravelStations() : supervisor::PrototypeTravelStations();
      // Cut the request where the shaped deceleration (ξ = 1) stops the hook at the station: 2/ωn
      // (Table 5.1 with α = 0) plus one sample.
      p.stop_lead_time = 2.0 * s.shaper_zeta / s.shaper_wn + sample_time;
      stations.emplace(p, x0);
    }
    if (s.rotary_shaper_wn > 0) rotary_shaper.emplace(s.rotary_shaper_wn, 1.0, sample_time);
  }

  SupervisionCommands Step(double t, const OperatorInputs& op, const SupervisionMeasurements& m) {
    while (next_mode < spec.modes.size() && spec.modes[next_mode].time <= t + 1e-12) {
      requested = ModeOf(spec.modes[next_mode++].mode);
    }
    // Joystick contacts from the ratio: a scenario gives the handle position, not the wiring.
    supervisor::JoystickInputs ji;
    ji.dead_man = op.dead_man > 0.5;
    const double tol = 0.05;
    ji.forward = op.joystick > tol;
    ji.backward = op.joystick < -tol;
    ji.middle = !ji.forward && !ji.backward;
    ji.ratio = ji.middle ? 0.0 : op.joystick;
    ji.weight_scale = std::min(1.0, weight_scale);
    const supervisor::JoystickOutputs jo = joystick.Step(ji, t);
    double request = jo.speed_request;
    if (stations) {
      request = stations->Step({m.hook_position, request, m.hook_speed, jo.at_middle, op.override_button > 0.5}, t)
                    .speed_request;
    }
    // Drilling references: the operator's, or the autonomous driller's, or after the WOB limiter.
    control::DrillingReferences<double> drill{op.rop_reference, op.rpm_reference};
    if (spec.autonomous == "rop") {
      drill.hook_speed = op.rop_reference;
    } else if (spec.autonomous == "wob1" || spec.autonomous == "wob2") {
      control::WobModeParams<double> wp{spec.wob_setpoint};
      wp.approach = spec.autonomous == "wob1" ? control::WobApproach::kBitModelInverse
                                              : control::WobApproach::kDifferenceRate;
      wp.bit_radius = bit_radius;
      wp.xi = xi;
      control::DrillingMeasurements<double> dm;
      dm.wob = m.wob;
      dm.hook_speed = m.hook_speed;
      dm.rotary_speed = m.rotary_speed;
      dm.rock_stiffness = m.rock_stiffness;
      // The ROP reference limits the driller, as chapter 8's ROP controller does.
      drill.hook_speed = std::max(0.0, std::min(op.rop_reference, control::WobMode<double>(wp).HookSpeedReference(dm)));
    } else if (spec.wob_limiter == "rop") {
      drill = rop_limiter.Update(m.wob, drill);
    } else if (spec.wob_limiter == "rpm") {
      drill = rpm_limiter.Update(m.wob, drill);
    } else if (spec.wob_limiter == "rpm_then_rop") {
      drill = combined_limiter.Update(m.wob, drill);
    }
    supervisor::OperationModesInputs mi;
    mi.requested = requested;
    mi.joystick_speed = request;
    mi.hook_position = m.hook_position;
    mi.hook_speed = m.hook_speed;
    mi.position_reference = op.position_reference;
    mi.rop_reference = drill.hook_speed;
    mi.rpm_reference = drill.rotary_speed;
    const supervisor::OperationModesOutputs mo = modes.Step(mi, t);
    double level = mo.hook_speed_request;
    if (mo.vertical == supervisor::VerticalControl::kPosition) {
      // TPC: stop the request where the shaped deceleration ends at the target (9.5.3).
      const double remaining = mo.position_reference - m.hook_position;
      if (std::abs(remaining) <= std::abs(hook_shaper.StoppingDistance()) + std::abs(hook_shaper.speed()) * h) {
        level = 0.0;
      }
    }
    if (mo.vertical == supervisor::VerticalControl::kHold) level = 0.0;
    SupervisionCommands c;
    const control::ShapedReference<double> r = hook_shaper.Update(level);
    c.hook_speed_reference = r.speed;
    c.hook_speed_rate = r.rate;
    if (rotary_shaper) {
      const control::ShapedReference<double> w = rotary_shaper->Update(mo.rotary_speed_reference);
      c.rotary_speed_reference = w.speed;
      c.rotary_speed_rate = w.rate;
    } else {
      c.rotary_speed_reference = mo.rotary_speed_reference;
    }
    c.on_bottom = mo.drilling;
    return c;
  }
};

Supervision::Supervision(const SupervisionSpec& spec, const RigSpec& rig, double x0, double sample_time)
    : impl_(std::make_unique<Impl>(spec, rig, x0, sample_time)) {}
Supervision::~Supervision() = default;

SupervisionCommands Supervision::Step(double t, const OperatorInputs& op, const SupervisionMeasurements& m) {
  return impl_->Step(t, op, m);
}

nlohmann::json Supervision::TransitionsJson() const {
  nlohmann::json all = nlohmann::json::array();
  for (auto& j : LogJson("joystick", impl_->joystick.log())) all.push_back(j);
  if (impl_->stations) {
    for (auto& j : LogJson("travel_stations", impl_->stations->log())) all.push_back(j);
  }
  for (auto& j : LogJson("operation_modes", impl_->modes.log())) all.push_back(j);
  return all;
}

}  // namespace derrick::app
