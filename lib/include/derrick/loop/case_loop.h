#pragma once

// One case of a closed-loop simulation (`derrick simulate`): the ClosedLoop on one plant type with
// simulate's driver (scenario channels, operator chain, latched switches, WOB manipulation) and its
// sinks (the log, the loop metrics (5.83)–(5.87), the stick-slip statistics).

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "derrick/loop/case_driver.h"
#include "derrick/loop/case_sinks.h"
#include "derrick/loop/closed_loop.h"
#include "derrick/loop/controller_config.h"
#include "derrick/loop/loop_controller.h"
#include "derrick/loop/simulation_setup.h"
#include "derrick/sim/signal_log.h"
#include "derrick/sim/simulator.h"
#include "derrick/supervisor/operator_chain.h"

namespace derrick::loop {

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
  bool has_supervision = false;  ///< the operator chain or the emergency stops ran
  std::vector<supervisor::TransitionRecord> transitions;  ///< the operator chain's, if it ran
};

/// Runs one case; throws DivergenceError if the simulation diverges.
template <class Plant>
void RunCase(const Plant& plant, typename Plant::State x0, const SimulationSetup& spec, const CaseConfig& c,
             double top_torque_max, double draw_torque_max, CaseResult& result) {
  using Traits = PlantTraits<Plant>;
  using Loop = SpeedLoop<double, AnyLoopController>;
  const double h = spec.clock.dt * spec.clock.control_every;
  auto make = [&](const ControllerConfig* s, LoopKind kind, double rig_max) -> std::optional<Loop> {
    if (!s) return std::nullopt;
    const double max = s->torque_max > 0 ? s->torque_max : rig_max;
    AnyLoopController controller = MakeLoopController(*s, LoopContext{kind, h, max, &spec.rig, c.sections});
    if (!controller) return std::nullopt;
    return Loop(std::move(controller), h);
  };
  std::optional<Loop> top = make(c.top_drive, LoopKind::kRotational, top_torque_max);
  std::optional<Loop> draw = make(c.drawworks, LoopKind::kVertical, draw_torque_max);
  DrawworksBias<double> bias;
  if constexpr (Traits::kHasHoist) {
    // A plant with a gravity model (derrick's own); an identified one has none, its logs were detrended.
    if constexpr (requires { Traits::Hoist(plant); }) {
      if (c.drawworks && c.drawworks->feedforward) bias.model = &Traits::Hoist(plant);
    }
  }

  CaseDriver<Plant> driver(plant, spec, c.shaping_wn, !top, !draw);
  CaseLogSink<Plant> log(plant, driver, spec.log_states, top.has_value(), draw.has_value(), spec.clock.LoggedRows(),
                         result.log);
  LoopMetricsSink metrics(h);
  StickSlipSink<Plant> stick_slip(plant, driver, spec.analysis_from, h);
  ClosedLoop<double, Plant, AnyLoopController, AnyLoopController, CaseDriver<Plant>, CaseLogSink<Plant>,
             LoopMetricsSink, StickSlipSink<Plant>>
      closed_loop(plant, driver, std::move(top), std::move(draw), bias, log, metrics, stick_slip);

  typename Plant::Input u{};
  if constexpr (Traits::kHasString) u.contact = model::BitContact::kOnBottom;
  const auto start = std::chrono::steady_clock::now();
  sim::Simulate(plant, spec.clock, closed_loop, x0, u, spec.state_bound);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.steps = spec.clock.steps;
  closed_loop.Finish();

  result.has_rotary = closed_loop.top().has_value();
  result.has_hoist = closed_loop.draw().has_value();
  result.top_drive_controller = closed_loop.top() ? closed_loop.top()->controller().name() : "";
  result.drawworks_controller = closed_loop.draw() ? closed_loop.draw()->controller().name() : "";
  result.rotary = metrics.rotary();
  result.hoist = metrics.hoist();
  result.has_string = Traits::kHasString;
  result.switch_times = driver.channels().player().switch_times();
  result.stick_slip = stick_slip.Result();
  result.has_supervision = driver.supervision() != nullptr || driver.stops() != nullptr;
  if (driver.supervision()) result.transitions = driver.supervision()->Transitions();
  if (driver.stops()) {
    for (supervisor::TransitionRecord& r : driver.stops()->Transitions()) result.transitions.push_back(std::move(r));
  }
}

}  // namespace derrick::loop
