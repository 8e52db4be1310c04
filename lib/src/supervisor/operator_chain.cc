#include "derrick/supervisor/operator_chain.h"

#include <cmath>
#include <optional>

#include "derrick/control/autonomous_drilling.h"
#include "derrick/control/reference_shaping.h"
#include "derrick/control/wob_limiter.h"
#include "derrick/model/hook.h"
#include "derrick/supervisor/joystick.h"
#include "derrick/supervisor/operation_modes.h"
#include "derrick/supervisor/travel_stations.h"

namespace derrick::supervisor {
namespace {

OperationMode ModeOf(const std::string& m) {
  if (m == "TPC") return OperationMode::kTpc;
  if (m == "TVC") return OperationMode::kTvc;
  if (m == "DVC") return OperationMode::kDvc;
  if (m == "RVC") return OperationMode::kRvc;
  if (m == "BRVC") return OperationMode::kBrvc;
  return OperationMode::kIdle;
}

template <class State>
void AppendLog(const char* machine, const TransitionLog<State>& log, std::vector<TransitionRecord>& out) {
  for (const auto& e : log.entries()) {
    out.push_back({machine, e.time, std::string(ToString(e.from)), std::string(ToString(e.to)), std::string(e.cause)});
  }
}

}  // namespace

struct Supervision::Impl {
  const SupervisionConfig& spec;
  double h;
  double weight_scale;
  double bit_radius, xi;
  Joystick joystick;
  std::optional<TravelStations> stations;
  OperationModes modes;
  control::SecondOrderShaper<double> hook_shaper;
  std::optional<control::SecondOrderShaper<double>> rotary_shaper;
  control::RopWobLimiter<double> rop_limiter;
  control::RotarySpeedWobLimiter<double> rpm_limiter;
  control::CombinedWobLimiter<double> combined_limiter;
  size_t next_mode = 0;
  OperationMode requested = OperationMode::kIdle;

  static JoystickParams JoystickParamsFor(const SupervisionConfig& s) {
    JoystickParams p;
    p.vsl_max = s.vsl_max;
    p.forward_hoists = s.forward_hoists;
    return p;
  }
  static control::WobLimiterOptions LimiterOptions(const SupervisionConfig& s) {
    control::WobLimiterOptions o;
    o.wob_max = s.wob_max;
    o.omega_max = s.omega_max;
    o.gain = s.wob_limiter_gain;
    o.form = s.wob_limiter_as_printed ? control::WobLimitForm::kAsPrinted : control::WobLimitForm::kIncremental;
    return o;
  }

  Impl(const SupervisionConfig& s, const model::RigConfig& rig, double x0, double sample_time)
      : spec(s),
        h(sample_time),
        joystick(JoystickParamsFor(s)),
        modes(OperationModesParams{.dwt = s.dwt, .prototype = rig.params.name == "prototype"}),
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
      TravelStationsParams p =
          s.stations == "field" ? FieldTravelStations() : PrototypeTravelStations();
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
    JoystickInputs ji;
    ji.dead_man = op.dead_man > 0.5;
    const double tol = 0.05;
    ji.forward = op.joystick > tol;
    ji.backward = op.joystick < -tol;
    ji.middle = !ji.forward && !ji.backward;
    ji.ratio = ji.middle ? 0.0 : op.joystick;
    ji.weight_scale = std::min(1.0, weight_scale);
    const JoystickOutputs jo = joystick.Step(ji, t);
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
      wp.start_speed = spec.wob_start_speed;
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
    OperationModesInputs mi;
    mi.requested = requested;
    mi.joystick_speed = request;
    mi.hook_position = m.hook_position;
    mi.hook_speed = m.hook_speed;
    mi.position_reference = op.position_reference;
    mi.rop_reference = drill.hook_speed;
    mi.rpm_reference = drill.rotary_speed;
    mi.emergency_stop = op.emergency_stop;
    const OperationModesOutputs mo = modes.Step(mi, t);
    double level = mo.hook_speed_request;
    if (mo.vertical == VerticalControl::kPosition) {
      // TPC: stop the request where the shaped deceleration ends at the target (9.5.3).
      const double remaining = mo.position_reference - m.hook_position;
      if (std::abs(remaining) <= std::abs(hook_shaper.StoppingDistance()) + std::abs(hook_shaper.speed()) * h) {
        level = 0.0;
      }
    }
    if (mo.vertical == VerticalControl::kHold) level = 0.0;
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

Supervision::Supervision(const SupervisionConfig& spec, const model::RigConfig& rig, double x0, double sample_time)
    : impl_(std::make_unique<Impl>(spec, rig, x0, sample_time)) {}
Supervision::~Supervision() = default;

SupervisionCommands Supervision::Step(double t, const OperatorInputs& op, const SupervisionMeasurements& m) {
  return impl_->Step(t, op, m);
}

std::vector<TransitionRecord> Supervision::Transitions() const {
  std::vector<TransitionRecord> all;
  AppendLog("joystick", impl_->joystick.log(), all);
  if (impl_->stations) AppendLog("travel_stations", impl_->stations->log(), all);
  AppendLog("operation_modes", impl_->modes.log(), all);
  return all;
}

}  // namespace derrick::supervisor
