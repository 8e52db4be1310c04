#pragma once

#include <string>
#include <vector>

#include "derrick/sim/signal.h"

namespace derrick::sim {

/// A switch that replaces a scenario channel's signal once a watched quantity crosses a threshold,
/// and keeps it replaced (latched). 9.1.2 is the example: "when the bit speed reaches 3 rpm, the
/// vertical speed is suddenly increased to 1000 ft/min".
struct LatchedSwitch {
  std::string channel;  ///< the channel whose signal is replaced
  std::string watch;    ///< the watched signal (a plant output), by name
  double threshold = 0; ///< SI
  bool rising = true;   ///< trigger when watch ≥ threshold (else watch ≤ threshold)
  Signal then;          ///< the channel's signal after the switch
};

/// A scenario as data (DESIGN.md §4): named channels (references, disturbances, rock stiffness,
/// contact, ...) as functions of time, plus latched switches. ScenarioPlayer runs it.
class Scenario final {
 public:
  /// Adds or replaces channel `name`.
  void Set(const std::string& name, Signal signal);
  void AddSwitch(LatchedSwitch s) { switches_.push_back(std::move(s)); }

  bool Has(const std::string& name) const { return Index(name) >= 0; }
  int Index(const std::string& name) const;
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<Signal>& signals() const { return signals_; }
  const std::vector<LatchedSwitch>& switches() const { return switches_; }

 private:
  std::vector<std::string> names_;
  std::vector<Signal> signals_;
  std::vector<LatchedSwitch> switches_;
};

/// The running state of a scenario: current channel values and which switches have latched.
/// Evaluate() and Watch() allocate nothing.
class ScenarioPlayer final {
 public:
  /// `watch_names` are the names the switches may watch, in the order Watch() receives values.
  /// Throws InputError if a switch names an unknown channel or watch signal.
  ScenarioPlayer(const Scenario& scenario, const std::vector<std::string>& watch_names);

  /// Updates every channel to time t.
  void Evaluate(double t);
  /// One channel at time t (its own signal, or the switch that latched on it), without updating the others.
  double ValueAt(int channel, double t) const {
    return active_[channel] < 0 ? scenario_.signals()[channel](t) : scenario_.switches()[active_[channel]].then(t);
  }
  /// Latches the switches whose watched value crossed; `watched` holds the values of watch_names.
  /// Returns true if a switch latched at this call. `t` is recorded as the switch time.
  bool Watch(double t, const double* watched);

  double value(int channel) const { return values_[channel]; }
  const std::vector<double>& values() const { return values_; }
  /// Time each switch latched, or NaN if it has not.
  const std::vector<double>& switch_times() const { return switch_times_; }

 private:
  const Scenario& scenario_;
  std::vector<double> values_;
  std::vector<int> switch_channel_, switch_watch_;
  std::vector<bool> latched_;
  std::vector<int> active_;  ///< per channel: −1 = its own signal, else the switch index
  std::vector<double> switch_times_;
};

}  // namespace derrick::sim
