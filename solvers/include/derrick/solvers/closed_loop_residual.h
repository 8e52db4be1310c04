#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "derrick/loop/controller_config.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/metrics/performance.h"
#include "derrick/model/rig_config.h"
#include "derrick/model/sampled_speed_plant.h"
#include "derrick/sim/scenario.h"
#include "derrick/solvers/residual_model.h"

// The closed speed loop of a tuning scenario as a residual model (DESIGN.md §3–4): the controller
// of lib/loop's factory in the loop with the hoist or the torsional string, simulated in double
// and in Jets, so the solver differentiates the whole simulation with respect to the gains.

namespace derrick::solvers {

/// One operating point of a tuning job: a closed speed loop (the drawworks on the hoist, or the top
/// drive on the torsional string) driven by the channels of a sim::Scenario, named as a simulate
/// job names them (loop::kChannels): hook_speed_reference and vertical_disturbance for the vertical
/// loop; rotary_speed_reference, rotational_disturbance, hook_speed and rock_stiffness for the
/// rotational one. So the scenario a tune was tuned on is the [scenario] of a simulate job.
struct TuningScenario {
  std::string name;
  double duration = 2.0;      ///< s
  double dt = 1e-5;           ///< plant step, s
  double sample_time = 1e-4;  ///< controller sample time, s (a multiple of dt)
  double analysis_from = 0.0; ///< residuals from this time on, s
  double pipes = 100;         ///< on the hook (vertical) / in the string (rotational)
  /// Plant-only factors for robust tuning: the true hook mass (mpipes + mT) or string inertias, and
  /// the true mud friction or viscous damping, relative to the model the controller was designed on.
  double mass_factor = 1.0, friction_factor = 1.0;
  /// The loop's channels; absent ones are 0. Besides the plant's, "target": the response the loop
  /// should have (model-reference tuning, Simulink Design Optimization's "track reference
  /// signal"): when set, the tuned error is target − y instead of reference − y.
  sim::Scenario channels;
  bool on_bottom = false;     ///< rotational: the bit touches the rock
  double initial_position = 0.0;  ///< vertical: hook position x(0), m
  double weight = 1.0;        ///< of this scenario's ISE in the total cost
  double effort_weight = 0.0; ///< ρ of ρ·∫(u/u_max)² dt added to the cost, (m/s)² or (rad/s)²
};

/// The channel name of the model-reference target.
inline constexpr const char* kTargetChannel = "target";

/// The reference channel of a loop: hook_speed_reference or rotary_speed_reference.
loop::Channel ReferenceChannel(loop::LoopKind kind);
/// The disturbance channel of a loop: vertical_disturbance or rotational_disturbance.
loop::Channel DisturbanceChannel(loop::LoopKind kind);
/// The scenario's signal on `name`, or the zero signal when it has none.
const sim::Signal& ChannelOf(const TuningScenario& s, const std::string& name);
inline const sim::Signal& ChannelOf(const TuningScenario& s, loop::Channel c) {
  return ChannelOf(s, std::string(loop::kChannels[c].name));
}

/// What every scenario of a job shares: the loop, the rig, the controller and which of its keys are tuned.
struct TuningLoopSetup {
  loop::LoopKind kind = loop::LoopKind::kVertical;
  model::RigConfig rig;
  bool ideal_actuator = false;
  loop::ControllerConfig controller;
  std::vector<std::string> tuned;  ///< controller keys, in parameter-vector order
  double torque_max = 0;           ///< N.m, resolved
  /// Non-empty: the vertical loop's plant is this identified model (model::LinearSpeedPlant: its
  /// continuous transfer function, highest power first) instead of derrick's hoist: the chapter-10
  /// workflow. Robust factors, the actuator and gravity compensation do not apply to it.
  std::vector<double> identified_numerator, identified_denominator;
  std::string identified_name;
  /// Set instead: the plant is this identified discrete-time model (model::SampledSpeedPlant: a
  /// NARX, nonlinear state-space, HW or WH model), started from rest for each simulation, in double
  /// and in the Jet of the tune's derivatives; its sample time in s, a whole number of steps dt.
  std::function<std::unique_ptr<model::SampledModel<double>>()> identified_sampled;
  std::function<std::unique_ptr<model::SampledModel<TuningJet>>()> identified_sampled_jet;
  double identified_sample_time = 0;

  /// Whether the plant is an identified model (either form) rather than derrick's rig model.
  bool identified() const { return !identified_denominator.empty() || static_cast<bool>(identified_sampled); }
  /// Back to derrick's rig model (the rig check of a tune on an identified model).
  void UseRigModel() {
    identified_numerator.clear();
    identified_denominator.clear();
    identified_sampled = nullptr;
    identified_sampled_jet = nullptr;
  }
};

/// A simulated response, for plots and the before/after metrics.
struct TuningResponse {
  std::vector<double> t, reference, measurement, command;
  metrics::Performance performance;  ///< (5.83)–(5.87) of e = r − y and u from analysis_from
};

/// Responses recorded by the solver's own simulations of a scenario, keyed by the tuned values, so a
/// tune job's "before" and "after" outputs reuse them instead of simulating the start and the end
/// again (a Jet pass carries the double simulation in its values: the same arithmetic, equal to
/// round-off, as the compiler may fuse multiply-adds differently). Only the first value-carrying pass of each evaluation records (the Jet pass that holds the
/// first parameter's direction); the first record (the start) and the latest few are kept, since the
/// end point is the last accepted evaluation. Thread-safe: the passes run on several threads.
class ResponseMemo {
 public:
  void Record(std::vector<double> tuned, TuningResponse response);
  /// The recorded response at these values (to 4 ulp, the round trip through the solver's scaling), if kept.
  std::optional<TuningResponse> Find(const std::vector<double>& tuned) const;

 private:
  static constexpr size_t kLatest = 3;
  struct Entry {
    std::vector<double> tuned;
    TuningResponse response;
  };
  mutable std::mutex mutex_;
  std::optional<Entry> first_;
  std::deque<Entry> latest_;
};

/// The residuals of one scenario: r_k = √h·e_k at every controller sample from analysis_from
/// (so Σr² is the sampled ISE (5.66)–(5.67)), then √(ρ·h)·u_k/u_max when the effort weight ρ > 0.
int NumTuningResiduals(const TuningScenario& s);

/// The scenario as a residual model over the tuned keys (double and Jet). Throws InputError for a
/// scenario that cannot be built (sample time not a multiple of dt, a controller the design rejects).
/// With a memo, every Jacobian pass also records its response there.
std::unique_ptr<ResidualModel> MakeTuningModel(const TuningLoopSetup& setup, const TuningScenario& scenario,
                                                        std::shared_ptr<ResponseMemo> memo = nullptr);

/// The scenario's sampled response y_k at every controller sample t_k = k·h from t = 0 (for the
/// step-response requirement tuners, which take the response, not residuals).
std::unique_ptr<ResidualModel> MakeResponseModel(const TuningLoopSetup& setup, const TuningScenario& scenario);

/// Builds the scenario's controller with the given tuned values, simulating nothing: throws the
/// controller's InputError for a gain it refuses (an observer bandwidth <= 0, a filter N <= 0).
void CheckTuningController(const TuningLoopSetup& setup, const TuningScenario& scenario,
                           const std::vector<double>& tuned_values);

/// Simulates the scenario in double with the given tuned values and records the response.
/// Throws DivergenceError if it diverges.
TuningResponse SimulateTuningResponse(const TuningLoopSetup& setup, const TuningScenario& scenario,
                                      const std::vector<double>& tuned_values);

}  // namespace derrick::solvers
