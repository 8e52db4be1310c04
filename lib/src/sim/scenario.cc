#include "derrick/sim/scenario.h"

#include <cmath>

#include "derrick/input_error.h"

namespace derrick::sim {

void Scenario::Set(const std::string& name, Signal signal) {
  const int i = Index(name);
  if (i >= 0) {
    signals_[i] = std::move(signal);
    return;
  }
  names_.push_back(name);
  signals_.push_back(std::move(signal));
}

int Scenario::Index(const std::string& name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

ScenarioPlayer::ScenarioPlayer(const Scenario& scenario, const std::vector<std::string>& watch_names)
    : scenario_(scenario),
      values_(scenario.names().size(), 0.0),
      latched_(scenario.switches().size(), false),
      active_(scenario.names().size(), -1),
      switch_times_(scenario.switches().size(), NAN) {
  for (const LatchedSwitch& s : scenario.switches()) {
    const int c = scenario.Index(s.channel);
    if (c < 0) throw InputError("scenario switch: unknown channel '" + s.channel + "'");
    int w = -1;
    for (size_t i = 0; i < watch_names.size(); ++i) {
      if (watch_names[i] == s.watch) w = static_cast<int>(i);
    }
    if (w < 0) {
      std::string known;
      for (const auto& n : watch_names) known += (known.empty() ? "" : ", ") + n;
      throw InputError("scenario switch: cannot watch '" + s.watch + "' (signals: " + known + ")");
    }
    switch_channel_.push_back(c);
    switch_watch_.push_back(w);
  }
}

void ScenarioPlayer::Evaluate(double t) {
  for (size_t c = 0; c < values_.size(); ++c) values_[c] = ValueAt(static_cast<int>(c), t);
}

bool ScenarioPlayer::Watch(double t, const double* watched) {
  bool any = false;
  for (size_t s = 0; s < latched_.size(); ++s) {
    if (latched_[s]) continue;
    const LatchedSwitch& sw = scenario_.switches()[s];
    const double v = watched[switch_watch_[s]];
    if (sw.rising ? v >= sw.threshold : v <= sw.threshold) {
      latched_[s] = true;
      active_[switch_channel_[s]] = static_cast<int>(s);
      switch_times_[s] = t;
      any = true;
    }
  }
  return any;
}

}  // namespace derrick::sim
