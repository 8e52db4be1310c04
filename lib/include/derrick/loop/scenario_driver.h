#pragma once

// The plain driver of a ClosedLoop: a sim::Scenario's channels (loop::kChannels, by name) become the
// plant's inputs and the loops' references. Tune's residual loop runs it as it is; simulate's
// CaseDriver adds the operator chain, the latched switches and the manipulated inputs on top.

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "derrick/loop/controller_config.h"
#include "derrick/loop/loop_driver.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/sim/scenario.h"

namespace derrick::loop {

template <typename T, class Plant>
class ScenarioDriver final {
 public:
  using Traits = PlantTraits<Plant>;
  using State = typename Plant::State;
  using Input = typename Plant::Input;

  /// `watch_names`: the plant signals the scenario's latched switches may watch (see
  /// sim::ScenarioPlayer). An open loop takes its motor command from the scenario's torque channel.
  /// Channels the scenario lacks read 0, except on_bottom, which reads `on_bottom`.
  ScenarioDriver(const sim::Scenario& scenario, const std::vector<std::string>& watch_names, bool top_open_loop,
                 bool draw_open_loop, double on_bottom = 1.0, bool references_every_step = true)
      : player_(scenario, watch_names), top_open_loop_(top_open_loop), draw_open_loop_(draw_open_loop) {
    channels_.fill(0.0);
    channels_[kOnBottom] = on_bottom;
    for (int c = 0; c < kChannelCount; ++c) {
      const int i = scenario.Index(std::string(kChannels[c].name));
      if (i < 0) continue;
      present_.emplace_back(c, i);
      const bool reference = c == kHookSpeedReference || c == kRotaryReference;
      (reference && !references_every_step ? references_ : inputs_).emplace_back(c, i);
    }
  }

  /// Every plant step: the plant's input channels (only the scenario's channels the loop knows; a
  /// tune's target is the sinks' business).
  void Exogenous(double t, Input& u) {
    for (const auto& [channel, index] : inputs_) channels_[channel] = player_.ValueAt(index, t);
    Apply(u);
  }
  /// At each controller sample: the references, which only the loops read (the log reads the
  /// channels at its rows, so with `references_every_step` they move at every plant step too).
  void BeforeSample(double t, const State&, Input&) {
    for (const auto& [channel, index] : references_) channels_[channel] = player_.ValueAt(index, t);
  }
  double Reference(LoopKind kind) const { return channels_[ReferenceOf(kind)]; }
  std::optional<double> ReferenceRate(LoopKind) const { return std::nullopt; }

  /// The channels as plant inputs (the open loops' commands, the disturbances, the rock, the contact).
  void Apply(Input& u) const { Traits::Apply(channels_.data(), top_open_loop_, draw_open_loop_, u); }

  static Channel ReferenceOf(LoopKind kind) {
    return kind == LoopKind::kVertical ? kHookSpeedReference : kRotaryReference;
  }
  /// Whether the scenario sets channel c.
  bool Has(int c) const {
    for (const auto& p : present_) {
      if (p.first == c) return true;
    }
    return false;
  }
  double channel(int c) const { return channels_[c]; }
  /// A channel the driver's owner computes (the operator chain's references); Apply() passes it on.
  void SetChannel(int c, double v) { channels_[c] = v; }
  sim::ScenarioPlayer& player() { return player_; }
  const sim::ScenarioPlayer& player() const { return player_; }

 private:
  sim::ScenarioPlayer player_;
  bool top_open_loop_, draw_open_loop_;
  std::array<double, kChannelCount> channels_{};
  std::vector<std::pair<int, int>> present_;  ///< (channel, scenario index) of the channels the scenario sets
  std::vector<std::pair<int, int>> inputs_, references_;  ///< of those, the ones set every step and at samples
};

static_assert(LoopDriver<ScenarioDriver<double, model::HoistPlant<double>>, model::HoistPlant<double>>);
static_assert(LoopDriver<ScenarioDriver<double, model::TorsionalPlant<double>>, model::TorsionalPlant<double>>);

}  // namespace derrick::loop
