#pragma once

// Runs one case of a closed-loop simulation on one plant type: scenario channels → plant inputs,
// the operator chain and the speed loops at the sample time, latched switches, logging, and the
// loop metrics (5.83)–(5.87).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "derrick/control/stick_slip_mitigation.h"
#include "derrick/metrics/performance.h"
#include "derrick/sim/scenario.h"
#include "derrick/sim/signal_log.h"
#include "derrick/sim/simulator.h"
#include "derrick/loop/controller_config.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/loop/simulation_setup.h"
#include "derrick/loop/speed_loop.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

/// Time in each branch of (3.57), and the size of the bit-speed oscillation, over the analysis window.
struct StickSlipStats {
  double stick_s = 0, transient_s = 0, slip_s = 0;
  int stick_events = 0;        ///< entries into the stick phase
  double first_stick_s = NAN;  ///< time of the first entry
  double max_bit_speed = 0;    ///< rad/s
  double min_bit_speed = INFINITY, mean_bit_speed = 0;  ///< rad/s
  double severity = 0;         ///< (max − min)/(2·mean) of the bit speed
  double reference = 0;        ///< rotary reference at the end, rad/s
};

struct CaseResult {
  int sections = 0;
  std::string label, file_suffix;
  std::string top_drive_controller, drawworks_controller;  ///< labels, "" when the loop is open
  sim::SignalLog log;
  bool has_rotary = false, has_hoist = false;
  metrics::Performance rotary, hoist;
  bool has_string = false;
  StickSlipStats stick_slip;
  std::vector<double> switch_times;
  double wall_s = 0;
  int64_t steps = 0;
  bool has_supervision = false;  ///< the operator chain ran
  std::vector<supervisor::TransitionRecord> transitions;  ///< the operator chain's, if it ran
};

template <class Plant>
class CaseLoop final {
 public:
  using Traits = PlantTraits<Plant>;
  using State = typename Plant::State;
  using Input = typename Plant::Input;

  CaseLoop(const Plant& plant, const SimulationSetup& spec, const CaseConfig& c, const std::vector<std::string>& watch_names,
           double top_torque_max, double draw_torque_max, CaseResult& result)
      : plant_(plant),
        spec_(spec),
        player_(spec.scenario, watch_names),
        result_(result),
        h_(spec.clock.dt * spec.clock.control_every) {
    for (int i = 0; i < kChannelCount; ++i) channel_index_[i] = spec.scenario.Index(std::string(kChannels[i].name));
    channels_.fill(0.0);
    channels_[kOnBottom] = 1.0;
    auto make = [&](std::optional<SpeedLoop<double, AnyLoopController>>& loop, const ControllerConfig* s, LoopKind kind,
                    double rig_max) {
      if (!s) return;
      const double max = s->torque_max > 0 ? s->torque_max : rig_max;
      AnyLoopController controller = MakeLoopController(*s, LoopContext{kind, h_, max, &spec.rig, c.sections});
      if (controller) loop.emplace(std::move(controller), h_);
    };
    make(top_ctl_, c.top_drive, LoopKind::kRotational, top_torque_max);
    make(draw_ctl_, c.drawworks, LoopKind::kVertical, draw_torque_max);
    draw_feedforward_ = c.drawworks && c.drawworks->feedforward;
    if (spec.supervision.enabled) {
      supervision_spec_ = spec.supervision;
      if (c.shaping_wn > 0) supervision_spec_.shaper_wn = c.shaping_wn;
      supervision_ = std::make_unique<supervisor::Supervision>(supervision_spec_, spec.rig, spec.initial_hook_position, h_);
      channels_[kDeadMan] = 1.0;
      // The supervisor owns these channels; they are logged like scenario channels.
      for (Channel ch : kSupervisedChannels) supervised_[ch] = true;
    }
    for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) {
      const std::string_view n = Plant::kSignalNames[i];
      if (n == "friction_phase") phase_index_ = static_cast<int>(i);
      // The measured motor torques that cascaded inner loops and anti-windup see.
      if (n == (Traits::kHasHoist && Traits::kHasString ? "top_drive_torque" : "motor_torque")) {
        top_torque_index_ = static_cast<int>(i);
      }
      if (n == (Traits::kHasString ? "drawworks_torque" : "motor_torque")) draw_torque_index_ = static_cast<int>(i);
      if (n == "hook_position") position_index_ = static_cast<int>(i);
      if (n == "hook_speed") hook_speed_index_ = static_cast<int>(i);
      if (n == "wob") wob_index_ = static_cast<int>(i);
      if (n == "top_drive_speed") rotary_index_ = static_cast<int>(i);
    }
    // Log columns: the plant's signals, then the scenario channels, then the controller commands.
    std::vector<std::string> names, units;
    for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) {
      names.emplace_back(Plant::kSignalNames[i]);
      units.emplace_back(Plant::kSignalUnits[i]);
    }
    for (int c = 0; c < kChannelCount; ++c) {
      if (channel_index_[c] < 0 && !supervised_[c]) continue;
      names.emplace_back(kChannels[c].name);
      units.emplace_back(kChannels[c].unit);
      logged_channels_.push_back(c);
    }
    if (spec.log_states) {
      // Every state not already logged as a plant signal (e.g. section1_speed, bit_angle).
      for (int i = 0; i < plant.num_states(); ++i) {
        const std::string n = plant.StateName(i);
        if (std::find(names.begin(), names.end(), n) != names.end()) continue;
        names.push_back(n);
        units.emplace_back(plant.StateUnit(i));
        logged_states_.push_back(i);
      }
    }
    if (top_ctl_) names.emplace_back("top_drive_command"), units.emplace_back("N.m");
    if (draw_ctl_) names.emplace_back("drawworks_command"), units.emplace_back("N.m");
    row_.assign(names.size(), 0.0);
    watched_.assign(Plant::kSignalNames.size(), 0.0);
    result_.log.Reset(std::move(names), std::move(units), spec.clock.LoggedRows());
  }

  void Exogenous(int64_t, double t, Input& u) {
    player_.Evaluate(t);
    for (int c = 0; c < kChannelCount; ++c) {
      if (channel_index_[c] >= 0) channels_[c] = player_.value(channel_index_[c]);
    }
    Traits::Apply(channels_.data(), !top_ctl_, !draw_ctl_, u);
    if constexpr (std::is_same_v<Plant, model::TorsionalPlant<double>>) {
      if (!std::isnan(manipulated_hook_speed_)) u.hook_speed = manipulated_hook_speed_;  // held between samples
    }
  }

  void Sample(int64_t, double t, const State& x, Input& u) {
    plant_.EvaluateSignals(x, u, watched_.data());
    if (player_.Watch(t, watched_.data())) {
      // A latched switch takes effect at this sample.
      Exogenous(0, t, u);
    }
    double top_rate = NAN, draw_rate = NAN;
    if (supervision_) {
      const supervisor::OperatorInputs op{channels_[kJoystick],           channels_[kDeadMan],      channels_[kOverride],
                              channels_[kPositionReference], channels_[kRopReference], channels_[kRpmReference]};
      supervisor::SupervisionMeasurements m;
      m.hook_position = position_index_ >= 0 ? watched_[position_index_] : 0.0;
      m.hook_speed = hook_speed_index_ >= 0 ? watched_[hook_speed_index_] : 0.0;
      m.wob = wob_index_ >= 0 ? watched_[wob_index_] : 0.0;
      m.rotary_speed = rotary_index_ >= 0 ? watched_[rotary_index_] : 0.0;
      m.rock_stiffness = channels_[kRockStiffness];
      const supervisor::SupervisionCommands cmd = supervision_->Step(t, op, m);
      channels_[kHookSpeedReference] = cmd.hook_speed_reference;
      channels_[kRotaryReference] = cmd.rotary_speed_reference;
      channels_[kOnBottom] = cmd.on_bottom ? 1.0 : 0.0;
      draw_rate = cmd.hook_speed_rate;
      top_rate = cmd.rotary_speed_rate;
      Traits::Apply(channels_.data(), !top_ctl_, !draw_ctl_, u);
    }
    if constexpr (std::is_same_v<Plant, model::TorsionalPlant<double>>) {
      if (spec_.wob_manipulation_p > 0 && channels_[kRotaryReference] > 0 && channels_[kRockStiffness] > 0) {
        // (5.76)–(5.79): the WOB follows the bit speed, W = KW·|ωb| + W0, through the hook speed that
        // makes (3.33) give it; the scenario's hook speed is the nominal vref.
        const model::RigParams& p = spec_.rig.params;
        const control::WobManipulation<double> wm(control::WobManipulationParams<double>{
            p.bit_radius, channels_[kRockStiffness], p.xi, channels_[kHookSpeed], channels_[kRotaryReference],
            spec_.wob_manipulation_p});
        const double wb = x[Traits::BitSpeedIndex(plant_)];
        manipulated_hook_speed_ = wm.HookSpeedFor(wm.Evaluate(wb), wb, p.omega_guard);
        u.hook_speed = manipulated_hook_speed_;
      }
    }
    if constexpr (Traits::kHasString) {
      if (top_ctl_) {
        const double r = channels_[kRotaryReference], y = x[Traits::TopDriveSpeedIndex(plant_)];
        top_command_ = top_ctl_->Sample(r, y, watched_[top_torque_index_], 0.0, RateOf(top_rate));
        Traits::TopCommand(u) = top_command_;
        rotary_.Add(t, r - y, top_command_, h_);
      }
      if (t >= spec_.analysis_from) AccumulateStickSlip(t, x);
    }
    if constexpr (Traits::kHasHoist) {
      if (draw_ctl_) {
        const double r = channels_[kHookSpeedReference], y = x[Traits::HookSpeedIndex(plant_)];
        double bias = 0;
        if (draw_feedforward_) {
          // Gravity compensation: the static torque of (3.19) at the current hook position.
          if constexpr (std::is_same_v<Plant, model::HoistPlant<double>>) {
            bias = plant_.StaticMotorTorque(x[2], 0.0);
          } else {
            bias = plant_.hoist().StaticMotorTorque(x[2], 0.0);
          }
        }
        draw_command_ = draw_ctl_->Sample(r, y, watched_[draw_torque_index_], bias, RateOf(draw_rate));
        *Traits::DrawworksCommand(u) = draw_command_;
        hoist_.Add(t, r - y, draw_command_, h_);
      }
    }
  }

  void Log(int64_t, double t, const State& x, const Input& u) {
    plant_.EvaluateSignals(x, u, row_.data());
    size_t k = Plant::kSignalNames.size();
    for (int c : logged_channels_) row_[k++] = channels_[c];
    for (int i : logged_states_) row_[k++] = x[i];
    if (top_ctl_) row_[k++] = top_command_;
    if (draw_ctl_) row_[k++] = draw_command_;
    result_.log.Append(t, row_.data());
  }

  void Finish() {
    result_.has_rotary = top_ctl_.has_value();
    result_.has_hoist = draw_ctl_.has_value();
    result_.top_drive_controller = top_ctl_ ? top_ctl_->controller().name() : "";
    result_.drawworks_controller = draw_ctl_ ? draw_ctl_->controller().name() : "";
    result_.rotary = rotary_.Result();
    result_.hoist = hoist_.Result();
    result_.has_string = Traits::kHasString;
    result_.switch_times = player_.switch_times();
    StickSlipStats& s = result_.stick_slip;
    if (samples_ > 0) {
      s.mean_bit_speed = bit_sum_ / samples_;
      s.severity = s.mean_bit_speed != 0 ? (s.max_bit_speed - s.min_bit_speed) / (2.0 * s.mean_bit_speed) : 0.0;
    }
    s.reference = channels_[kRotaryReference];
    result_.has_supervision = supervision_ != nullptr;
    if (supervision_) result_.transitions = supervision_->Transitions();
  }

 private:
  // The operator chain's shaped references carry their own rate; NaN when it does not run.
  static std::optional<double> RateOf(double chain_rate) {
    return std::isnan(chain_rate) ? std::nullopt : std::optional<double>(chain_rate);
  }

  void AccumulateStickSlip(double t, const State& x) {
    StickSlipStats& s = result_.stick_slip;
    const int phase = phase_index_ >= 0 ? static_cast<int>(watched_[phase_index_]) : 2;
    if (phase == 0) {
      s.stick_s += h_;
      if (last_phase_ != 0) {
        ++s.stick_events;
        if (std::isnan(s.first_stick_s)) s.first_stick_s = t;
      }
    } else if (phase == 1) {
      s.transient_s += h_;
    } else {
      s.slip_s += h_;
    }
    last_phase_ = phase;
    const double wb = x[Traits::BitSpeedIndex(plant_)];
    s.max_bit_speed = std::max(s.max_bit_speed, wb);
    s.min_bit_speed = std::min(s.min_bit_speed, wb);
    bit_sum_ += wb;
    ++samples_;
  }

  const Plant& plant_;
  const SimulationSetup& spec_;
  sim::ScenarioPlayer player_;
  CaseResult& result_;
  double h_;
  std::array<int, kChannelCount> channel_index_{};
  std::array<double, kChannelCount> channels_{};
  std::optional<SpeedLoop<double, AnyLoopController>> top_ctl_, draw_ctl_;
  supervisor::SupervisionConfig supervision_spec_;  // this case's copy (the shaping sweep changes ωn)
  std::unique_ptr<supervisor::Supervision> supervision_;
  std::array<bool, kChannelCount> supervised_{};
  int position_index_ = -1, hook_speed_index_ = -1, wob_index_ = -1, rotary_index_ = -1;
  bool draw_feedforward_ = false;
  int top_torque_index_ = 0, draw_torque_index_ = 0;
  metrics::PerformanceAccumulator rotary_, hoist_;
  std::vector<int> logged_channels_, logged_states_;
  std::vector<double> row_, watched_;
  int phase_index_ = -1, last_phase_ = -1;
  double top_command_ = 0, draw_command_ = 0;  // held controller outputs, N.m
  double manipulated_hook_speed_ = NAN;         // m/s, while WOB manipulation acts
  double bit_sum_ = 0;
  int64_t samples_ = 0;
};

/// Runs one case; throws DivergenceError if the simulation diverges.
template <class Plant>
void RunCase(const Plant& plant, typename Plant::State x0, const SimulationSetup& spec, const CaseConfig& c,
             double top_torque_max, double draw_torque_max, CaseResult& result) {
  std::vector<std::string> watch;
  for (const char* n : Plant::kSignalNames) watch.emplace_back(n);
  CaseLoop<Plant> loop(plant, spec, c, watch, top_torque_max, draw_torque_max, result);
  typename Plant::Input u{};
  if constexpr (PlantTraits<Plant>::kHasString) u.contact = model::BitContact::kOnBottom;
  const auto start = std::chrono::steady_clock::now();
  sim::Simulate(plant, spec.clock, loop, x0, u, spec.state_bound);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.steps = spec.clock.steps;
  loop.Finish();
}

}  // namespace derrick::loop
