#pragma once

// simulate's driver of a ClosedLoop: the scenario's channels (ScenarioDriver), and before each
// controller sample the latched switches, the operator chain (chapter 7: the supervisor writes the
// references and the on-bottom flag) and the WOB manipulation (5.76)–(5.79).

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "derrick/control/stick_slip_mitigation.h"
#include "derrick/loop/loop_driver.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/loop/scenario_driver.h"
#include "derrick/loop/simulation_setup.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

template <class Plant>
class CaseDriver final {
 public:
  using Traits = PlantTraits<Plant>;
  using State = typename Plant::State;
  using Input = typename Plant::Input;
  static constexpr bool kTorsional = std::is_same_v<Plant, model::TorsionalPlant<double>>;

  /// `shaping_wn` > 0 overrides the operator chain's shaper (a case of a shaping sweep).
  CaseDriver(const Plant& plant, const SimulationSetup& spec, double shaping_wn, bool top_open_loop, bool draw_open_loop)
      : plant_(plant), spec_(spec), channels_(spec.scenario, WatchNames(), top_open_loop, draw_open_loop) {
    if (spec.supervision.enabled) {
      supervision_config_ = spec.supervision;
      if (shaping_wn > 0) supervision_config_.shaper_wn = shaping_wn;
      supervision_ = std::make_unique<supervisor::Supervision>(supervision_config_, spec.rig, spec.initial_hook_position,
                                                               spec.clock.dt * spec.clock.control_every);
      channels_.SetChannel(kDeadMan, 1.0);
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
    if constexpr (kTorsional) {
      if (!std::isnan(manipulated_hook_speed_)) u.hook_speed = manipulated_hook_speed_;  // held between samples
    }
  }

  void BeforeSample(double t, const State& x, Input& u) {
    plant_.EvaluateSignals(x, u, signals_.data());
    if (channels_.player().Watch(t, signals_.data())) Exogenous(t, u);  // a latched switch acts at this sample
    top_rate_ = draw_rate_ = std::nullopt;
    if (supervision_) Supervise(t, u);
    if constexpr (kTorsional) ManipulateWob(x, u);
  }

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
    supervisor::SupervisionMeasurements m;
    m.hook_position = position_index_ >= 0 ? signals_[position_index_] : 0.0;
    m.hook_speed = hook_speed_index_ >= 0 ? signals_[hook_speed_index_] : 0.0;
    m.wob = wob_index_ >= 0 ? signals_[wob_index_] : 0.0;
    m.rotary_speed = rotary_index_ >= 0 ? signals_[rotary_index_] : 0.0;
    m.rock_stiffness = ch(kRockStiffness);
    const supervisor::SupervisionCommands cmd = supervision_->Step(t, op, m);
    channels_.SetChannel(kHookSpeedReference, cmd.hook_speed_reference);
    channels_.SetChannel(kRotaryReference, cmd.rotary_speed_reference);
    channels_.SetChannel(kOnBottom, cmd.on_bottom ? 1.0 : 0.0);
    // The shaped references carry their own rate.
    draw_rate_ = RateOf(cmd.hook_speed_rate);
    top_rate_ = RateOf(cmd.rotary_speed_rate);
    channels_.Apply(u);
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
  std::vector<double> signals_;
  int position_index_ = -1, hook_speed_index_ = -1, wob_index_ = -1, rotary_index_ = -1;
  std::optional<double> top_rate_, draw_rate_;
  double manipulated_hook_speed_ = NAN;  // m/s, while WOB manipulation acts
};

static_assert(LoopDriver<CaseDriver<model::DrillingPlant<double>>, model::DrillingPlant<double>>);

}  // namespace derrick::loop
