#pragma once

// simulate's driver of a ClosedLoop: the scenario's channels (ScenarioDriver), and before each
// controller sample the latched switches, the operator chain (chapter 7: the supervisor writes the
// references and the on-bottom flag), the emergency stops with their injected faults (6.4,
// stop_supervision.h) and the WOB manipulation (5.76)–(5.79).

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "derrick/control/stick_slip_mitigation.h"
#include "derrick/input_error.h"
#include "derrick/loop/loop_driver.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/loop/scenario_driver.h"
#include "derrick/loop/simulation_setup.h"
#include "derrick/loop/stop_supervision.h"
#include "derrick/model/gearbox.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

template <class Plant>
class CaseDriver final {
 public:
  using Traits = PlantTraits<Plant>;
  using State = typename Plant::State;
  using Input = typename Plant::Input;
  static constexpr bool kTorsional = std::is_same_v<Plant, model::TorsionalPlant<double>>;
  /// A plant the emergency stops can act on: derrick's own hoist (a gravity model, a brake).
  static constexpr bool kStoppable = requires(const Plant& p) { Traits::Hoist(p); };

  /// `shaping_wn` > 0 overrides the operator chain's shaper (a case of a shaping sweep).
  CaseDriver(const Plant& plant, const SimulationSetup& spec, double shaping_wn, bool top_open_loop, bool draw_open_loop)
      : plant_(plant),
        spec_(spec),
        channels_(spec.scenario, WatchNames(), top_open_loop, draw_open_loop),
        draw_open_loop_(draw_open_loop) {
    if (spec.supervision.enabled) {
      supervision_config_ = spec.supervision;
      if (shaping_wn > 0) supervision_config_.shaper_wn = shaping_wn;
      supervision_ = std::make_unique<supervisor::Supervision>(supervision_config_, spec.rig, spec.initial_hook_position,
                                                               spec.clock.dt * spec.clock.control_every);
      channels_.SetChannel(kDeadMan, 1.0);
    }
    if constexpr (kStoppable) {
      if (spec.faults.enabled) stops_ = std::make_unique<StopSupervision>(spec.faults, spec.clock.dt * spec.clock.control_every);
    } else {
      if (spec.faults.enabled) throw InputError("[faults]: the emergency stops need the hoist or drilling plant");
    }
    for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) {
      const std::string_view n = Plant::kSignalNames[i];
      if (n == "hook_position") position_index_ = static_cast<int>(i);
      if (n == "hook_speed") hook_speed_index_ = static_cast<int>(i);
      if (n == "wob") wob_index_ = static_cast<int>(i);
      if (n == "top_drive_speed") rotary_index_ = static_cast<int>(i);
    }
    signals_.assign(Plant::kSignalNames.size(), 0.0);
  }

  /// The names latched switches may watch: the plant's signals.
  static std::vector<std::string> WatchNames() { return {Plant::kSignalNames.begin(), Plant::kSignalNames.end()}; }

  void Exogenous(double t, Input& u) {
    channels_.Exogenous(t, u);
    if (stops_) ApplyFaults(t, u);
    if constexpr (kTorsional) {
      if (!std::isnan(manipulated_hook_speed_)) u.hook_speed = manipulated_hook_speed_;  // held between samples
    }
  }

  void BeforeSample(double t, const State& x, Input& u) {
    plant_.EvaluateSignals(x, u, signals_.data());
    if (channels_.player().Watch(t, signals_.data())) Exogenous(t, u);  // a latched switch acts at this sample
    top_rate_ = draw_rate_ = std::nullopt;
    if (supervision_) Supervise(t, u);
    if constexpr (kStoppable) {
      if (stops_) SampleStops(t, x, u);
    }
    if constexpr (kTorsional) ManipulateWob(x, u);
  }

  /// After the loops: the share of the drawworks command that reaches the motor under the faults
  /// and the stop in force.
  void AfterLoops(double t, const State&, Input& u) {
    if constexpr (kStoppable) {
      if (stops_ && !draw_open_loop_) *Traits::DrawworksCommand(u) *= stops_->DrawworksTorqueFactor(t);
    }
  }

  /// The values of the columns the emergency stops add to the log (kStopLogColumns), now.
  void StopValues(double t, double* out) const {
    out[0] = static_cast<double>(static_cast<int>(stops_->outputs().active));
    out[1] = stops_->BrakeCapacity(t);
    out[2] = stops_->hook_load_reading();
    out[3] = stops_->hook_speed_reading();
  }
  const StopSupervision* stops() const { return stops_.get(); }

  double Reference(LoopKind kind) const { return channels_.Reference(kind); }
  std::optional<double> ReferenceRate(LoopKind kind) const {
    return kind == LoopKind::kVertical ? draw_rate_ : top_rate_;
  }

  /// The plant's signals at the last sample (kSignalNames order).
  const std::vector<double>& signals() const { return signals_; }
  const ScenarioDriver<double, Plant>& channels() const { return channels_; }
  /// Whether a channel is in the log: the scenario sets it, or the operator chain writes it.
  bool Logged(int c) const {
    if (channels_.Has(c)) return true;
    if (!supervision_) return false;
    for (Channel s : kSupervisedChannels) {
      if (s == c) return true;
    }
    return false;
  }
  const supervisor::Supervision* supervision() const { return supervision_.get(); }

 private:
  void Supervise(double t, Input& u) {
    const auto ch = [&](Channel c) { return channels_.channel(c); };
    const supervisor::OperatorInputs op{ch(kJoystick),           ch(kDeadMan),      ch(kOverride),
                                        ch(kPositionReference), ch(kRopReference), ch(kRpmReference)};
    supervisor::OperatorInputs op_now = op;
    op_now.emergency_stop = stops_ && stops_->stopping();
    supervisor::SupervisionMeasurements m;
    m.hook_position = position_index_ >= 0 ? signals_[position_index_] : 0.0;
    if (stops_) m.hook_position = stops_->StationsPosition(t, m.hook_position);
    m.hook_speed = hook_speed_index_ >= 0 ? signals_[hook_speed_index_] : 0.0;
    m.wob = wob_index_ >= 0 ? signals_[wob_index_] : 0.0;
    m.rotary_speed = rotary_index_ >= 0 ? signals_[rotary_index_] : 0.0;
    m.rock_stiffness = ch(kRockStiffness);
    const supervisor::SupervisionCommands cmd = supervision_->Step(t, op_now, m);
    channels_.SetChannel(kHookSpeedReference, cmd.hook_speed_reference);
    channels_.SetChannel(kRotaryReference, cmd.rotary_speed_reference);
    channels_.SetChannel(kOnBottom, cmd.on_bottom ? 1.0 : 0.0);
    // The shaped references carry their own rate.
    draw_rate_ = RateOf(cmd.hook_speed_rate);
    top_rate_ = RateOf(cmd.rotary_speed_rate);
    channels_.Apply(u);
  }

  // The faults' forces, the brake, the drive's share of an open-loop command and the stop's bounds on
  // the references, on inputs that channels_.Apply() has just written afresh.
  void ApplyFaults(double t, Input& u) {
    if constexpr (kStoppable) {
      Traits::VerticalDisturbance(u) += stops_->HookForce(t);
      if constexpr (requires { Traits::RotationalDisturbance(u); }) Traits::RotationalDisturbance(u) += stops_->TopDriveTorque(t);
      u.brake_capacity = stops_->BrakeCapacity(t);
      if (draw_open_loop_) *Traits::DrawworksCommand(u) *= stops_->DrawworksTorqueFactor(t);
      if (stops_->stopping()) {
        channels_.SetChannel(kHookSpeedReference, stops_->LimitHookReference(channels_.channel(kHookSpeedReference)));
        channels_.SetChannel(kRotaryReference, stops_->LimitRotaryReference(t, channels_.channel(kRotaryReference)));
      }
    }
  }

  // One sample of the emergency-stop chart from what the sensors would read (stop_supervision.h).
  void SampleStops(double t, const State& x, Input& u) {
    channels_.Apply(u);
    ApplyFaults(t, u);
    const model::HoistPlant<double>& hoist = Traits::Hoist(plant_);
    stop_xdot_.resize(x.size());  // allocates once: the state's size does not change in a case
    plant_.CalcDerivatives(x, u, stop_xdot_);
    const double a = stop_xdot_[3], v = x[3];
    const model::HookLoad<double> load = hoist.motion().LoadAt(x[2]);
    const double wob = wob_index_ >= 0 ? signals_[wob_index_] : channels_.channel(kWob);
    StopSensorValues s;
    s.hook_position = x[2];
    s.hook_speed = v;
    // The lines' pull on the hook: (3.19) without the drum's share of the equivalent mass.
    s.hook_load = load.submerged_weight - wob - hoist.motion().hook().mud_friction * v + Traits::VerticalDisturbance(u) -
                  load.m_hook * a;
    if (!(u.brake_capacity > 0.0)) {
      const double drum_torque = model::DrumTorque(Traits::DrawTorque(plant_, x, u), hoist.gear_ratio());
      const double lines = hoist.motion().hook().lines;
      s.drive_hook_load = lines * hoist.motion().FastlineForce(load, drum_torque, a, lines);  // (3.18)
    }
    if constexpr (Traits::kHasString) s.top_drive_torque = Traits::TopTorque(plant_, x, u);
    s.hook_speed_reference = channels_.channel(kHookSpeedReference);
    stops_->Sample(t, s);
    if (stops_->stopping()) draw_rate_ = top_rate_ = std::nullopt;  // the shaped rates no longer describe the references
    channels_.Apply(u);
    ApplyFaults(t, u);
  }

  static std::optional<double> RateOf(double rate) {
    return std::isnan(rate) ? std::nullopt : std::optional<double>(rate);
  }

  void ManipulateWob(const State& x, Input& u) {
    if (!(spec_.wob_manipulation_p > 0 && channels_.channel(kRotaryReference) > 0 &&
          channels_.channel(kRockStiffness) > 0)) {
      return;
    }
    // (5.76)–(5.79): the WOB follows the bit speed, W = KW·|ωb| + W0, through the hook speed that
    // makes (3.33) give it; the scenario's hook speed is the nominal vref.
    const model::RigParams& p = spec_.rig.params;
    const control::WobManipulation<double> wm(control::WobManipulationParams<double>{
        p.bit_radius, channels_.channel(kRockStiffness), p.xi, channels_.channel(kHookSpeed),
        channels_.channel(kRotaryReference), spec_.wob_manipulation_p});
    const double wb = x[Traits::BitSpeedIndex(plant_)];
    manipulated_hook_speed_ = wm.HookSpeedFor(wm.Evaluate(wb), wb, p.omega_guard);
    u.hook_speed = manipulated_hook_speed_;
  }

  const Plant& plant_;
  const SimulationSetup& spec_;
  ScenarioDriver<double, Plant> channels_;
  supervisor::SupervisionConfig supervision_config_;  // this case's copy, which Supervision refers to
  std::unique_ptr<supervisor::Supervision> supervision_;
  bool draw_open_loop_;
  std::unique_ptr<StopSupervision> stops_;
  State stop_xdot_;  // the plant's derivatives at a stop sample (the hook's acceleration), reused
  std::vector<double> signals_;
  int position_index_ = -1, hook_speed_index_ = -1, wob_index_ = -1, rotary_index_ = -1;
  std::optional<double> top_rate_, draw_rate_;
  double manipulated_hook_speed_ = NAN;  // m/s, while WOB manipulation acts
};

static_assert(LoopDriver<CaseDriver<model::DrillingPlant<double>>, model::DrillingPlant<double>>);

}  // namespace derrick::loop
