#pragma once

// What simulate's ClosedLoop records of a case: the SignalLog (the plant's signals, the channels,
// the states, the commands), the loop metrics (5.83)–(5.87) and the stick-slip statistics of (3.57).

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "derrick/loop/case_driver.h"
#include "derrick/loop/closed_loop.h"
#include "derrick/metrics/performance.h"
#include "derrick/sim/signal_log.h"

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

/// The log of a case: the plant's signals, then the channels the scenario or the operator chain
/// sets, then the emergency stops' columns (with [faults]), then (log_states) every state not already a signal, then the controller commands.
template <class Plant>
class CaseLogSink final : public NullSink {
 public:
  CaseLogSink(const Plant& plant, const CaseDriver<Plant>& driver, bool log_states, bool top_closed, bool draw_closed,
              int64_t rows, sim::SignalLog& log)
      : plant_(plant), driver_(driver), top_closed_(top_closed), draw_closed_(draw_closed), log_(log) {
    std::vector<std::string> names, units;
    for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) {
      names.emplace_back(Plant::kSignalNames[i]);
      units.emplace_back(Plant::kSignalUnits[i]);
    }
    for (int c = 0; c < kChannelCount; ++c) {
      if (!driver.Logged(c)) continue;
      names.emplace_back(kChannels[c].name);
      units.emplace_back(kChannels[c].unit);
      logged_channels_.push_back(c);
    }
    if (driver.stops()) {
      for (const auto& [name, unit] : kStopLogColumns) names.emplace_back(name), units.emplace_back(unit);
    }
    if (log_states) {
      // Every state not already logged as a plant signal (e.g. section1_speed, bit_angle).
      for (int i = 0; i < plant.num_states(); ++i) {
        const std::string n = plant.StateName(i);
        if (std::find(names.begin(), names.end(), n) != names.end()) continue;
        names.push_back(n);
        units.emplace_back(plant.StateUnit(i));
        logged_states_.push_back(i);
      }
    }
    if (top_closed) names.emplace_back("top_drive_command"), units.emplace_back("N.m");
    if (draw_closed) names.emplace_back("drawworks_command"), units.emplace_back("N.m");
    row_.assign(names.size(), 0.0);
    log_.Reset(std::move(names), std::move(units), rows);
  }

  void OnLoopSample(const LoopSample<double>& s) {
    (s.kind == LoopKind::kRotational ? top_command_ : draw_command_) = s.command;
  }

  void OnLog(double t, const typename Plant::State& x, const typename Plant::Input& u) {
    plant_.EvaluateSignals(x, u, row_.data());
    size_t k = Plant::kSignalNames.size();
    for (int c : logged_channels_) row_[k++] = driver_.channels().channel(c);
    if (driver_.stops()) {
      driver_.StopValues(t, row_.data() + k);
      k += kStopLogColumns.size();
    }
    for (int i : logged_states_) row_[k++] = x[i];
    if (top_closed_) row_[k++] = top_command_;
    if (draw_closed_) row_[k++] = draw_command_;
    log_.Append(t, row_.data());
  }

 private:
  const Plant& plant_;
  const CaseDriver<Plant>& driver_;
  bool top_closed_, draw_closed_;
  sim::SignalLog& log_;
  std::vector<int> logged_channels_, logged_states_;
  std::vector<double> row_;
  double top_command_ = 0, draw_command_ = 0;  // held controller outputs, N.m
};

/// (5.83)–(5.87) of each loop's error r − y and motor command, over the whole case.
class LoopMetricsSink final : public NullSink {
 public:
  explicit LoopMetricsSink(double sample_time) : h_(sample_time) {}
  void OnLoopSample(const LoopSample<double>& s) {
    (s.kind == LoopKind::kRotational ? rotary_ : hoist_).Add(s.t, s.reference - s.measurement, s.command, h_);
  }
  metrics::Performance rotary() const { return rotary_.Result(); }
  metrics::Performance hoist() const { return hoist_.Result(); }

 private:
  double h_;
  metrics::PerformanceAccumulator rotary_, hoist_;
};

/// The friction phase of (3.57) and the bit speed at every sample from `analysis_from`.
template <class Plant>
class StickSlipSink final : public NullSink {
 public:
  StickSlipSink(const Plant& plant, const CaseDriver<Plant>& driver, double analysis_from, double sample_time)
      : plant_(plant), driver_(driver), analysis_from_(analysis_from), h_(sample_time) {
    for (size_t i = 0; i < Plant::kSignalNames.size(); ++i) {
      if (std::string_view(Plant::kSignalNames[i]) == "friction_phase") phase_index_ = static_cast<int>(i);
    }
  }

  void OnSample(double t, const typename Plant::State& x, const typename Plant::Input&) {
    if constexpr (PlantTraits<Plant>::kHasString) Accumulate(t, x);
  }

  /// The statistics, with the rotary reference at the end.
  StickSlipStats Result() const {
    StickSlipStats s = stats_;
    if (samples_ > 0) {
      s.mean_bit_speed = bit_sum_ / samples_;
      s.severity = s.mean_bit_speed != 0 ? (s.max_bit_speed - s.min_bit_speed) / (2.0 * s.mean_bit_speed) : 0.0;
    }
    s.reference = driver_.channels().channel(kRotaryReference);
    return s;
  }

 private:
  void Accumulate(double t, const typename Plant::State& x) {
    if (t < analysis_from_) return;
    StickSlipStats& s = stats_;
    const int phase = phase_index_ >= 0 ? static_cast<int>(driver_.signals()[phase_index_]) : 2;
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
    const double wb = x[PlantTraits<Plant>::BitSpeedIndex(plant_)];
    s.max_bit_speed = std::max(s.max_bit_speed, wb);
    s.min_bit_speed = std::min(s.min_bit_speed, wb);
    bit_sum_ += wb;
    ++samples_;
  }

  const Plant& plant_;
  const CaseDriver<Plant>& driver_;
  double analysis_from_, h_;
  int phase_index_ = -1, last_phase_ = -1;
  StickSlipStats stats_;
  double bit_sum_ = 0;
  int64_t samples_ = 0;
};

}  // namespace derrick::loop
