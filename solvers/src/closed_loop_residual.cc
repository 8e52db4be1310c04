// The closed speed loop of a tuning scenario, templated on the scalar so that Ceres differentiates
// the whole simulation with respect to the gains (DESIGN.md §3–4). This translation unit holds the
// Jet instantiation of every controller (lib/loop's factory) and both plants; keep it the only one.

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/linear_speed_plant.h"
#include "derrick/model/sampled_speed_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "derrick/loop/controller_factory.h"
#include "derrick/loop/closed_loop.h"
#include "derrick/loop/envelope_check.h"
#include "derrick/loop/scenario_driver.h"
#include "derrick/loop/speed_loop.h"
#include "derrick/solvers/closed_loop_residual.h"

namespace derrick::solvers {
namespace {

using loop::BasicLoopController;
using loop::GainValues;
using loop::kRunawayFactor;
using loop::LoopContext;
using loop::LoopKind;
using loop::MakeController;

// Divergence guard for the state vector: far above any physical torque (1e5 N·m), speed or position.
constexpr double kStateBound = 1e9;
// Elements of the rotational tuning plant: 2 lumps (top drive + BHA), the chapter-9 controller model.
constexpr int kRotationalElements = 1;

sim::SimulationClock ClockOf(const TuningScenario& s) {
  return sim::MakeClock(s.dt, s.duration, s.sample_time, s.sample_time, "scenario '" + s.name + "'");
}

// Controller samples at which residuals are written: k·h ≥ analysis_from, k·ce < steps.
int ErrorResiduals(const TuningScenario& s) {
  const sim::SimulationClock c = ClockOf(s);
  int n = 0;
  for (int64_t k = 0; k < c.steps; k += c.control_every) {
    if (c.TimeAt(k) >= s.analysis_from) ++n;
  }
  return n;
}

model::RigParams PlantParams(const TuningLoopSetup& setup, const TuningScenario& s) {
  model::RigParams p = setup.rig.params;
  p.pipe_mass *= s.mass_factor;
  p.m_top *= s.mass_factor;
  p.mud_friction *= s.friction_factor;
  return p;
}

template <typename T>
using RotationalPlant = model::TorsionalPlant<T, kRotationalElements>;

template <typename T>
RotationalPlant<T> MakeRotationalPlant(const TuningLoopSetup& setup, const TuningScenario& s) {
  model::StringOptions o;
  o.pipes = std::max(1.0, s.pipes);
  o.elements = kRotationalElements;
  o.convention = setup.rig.convention;
  o.split = setup.rig.split;
  return model::MakeTorsionalPlant<T, kRotationalElements>(setup.rig.params, o, model::BitEndOptions{},
                                                           setup.ideal_actuator);
}

LoopContext ContextOf(const TuningLoopSetup& setup, const TuningScenario& s, const model::RigConfig& design_rig) {
  return LoopContext{setup.kind, s.sample_time, setup.torque_max, &design_rig, kRotationalElements + 1};
}

// The scenario's channels, and the rig's envelope before every sample: outside it (issue 13, item
// 14) the gains are no candidate, however low the ISE, and the step that led there is rejected (a
// DivergenceError is a failed evaluation).
template <typename T, class Plant>
class TuningDriver final {
 public:
  using State = typename Plant::State;
  using Input = typename Plant::Input;
  using Traits = loop::PlantTraits<Plant>;
  static constexpr bool kVertical = Traits::kHasHoist && !Traits::kHasString;

  TuningDriver(const Plant& plant, const TuningScenario& s, const model::RigParams& envelope)
      : channels_(s.channels, {}, false, false, s.on_bottom ? 1.0 : 0.0, /*references_every_step=*/false),
        speed_index_(kVertical ? Traits::HookSpeedIndex(plant) : Traits::TopDriveSpeedIndex(plant)),
        max_speed_(kRunawayFactor * (kVertical ? envelope.max_hook_speed : envelope.max_rotary_speed)),
        top_travel_limit_(envelope.top_travel_limit) {}

  void Exogenous(double t, Input& u) { channels_.Exogenous(t, u); }
  void BeforeSample(double t, const State& x, Input& u) {
    channels_.BeforeSample(t, x, u);
    const double y = ValueOf(x[speed_index_]);
    if (std::abs(y) > max_speed_) {
      throw DivergenceError("the speed reached " + std::to_string(y) + ", beyond the rig's maximum " +
                                std::to_string(max_speed_) + " (envelope)",
                            t, "speed");
    }
    if constexpr (kVertical) {
      if (ValueOf(Traits::HookPosition(x)) < top_travel_limit_) {
        throw DivergenceError("the hook rose above the top travel limit (envelope)", t, "hook_position");
      }
    }
  }
  double Reference(LoopKind kind) const { return channels_.Reference(kind); }
  std::optional<double> ReferenceRate(LoopKind kind) const { return channels_.ReferenceRate(kind); }

 private:
  loop::ScenarioDriver<T, Plant> channels_;
  int speed_index_;
  double max_speed_, top_travel_limit_;
};

// What y should follow: the reference, or the target response when the scenario has one.
struct Tracked {
  const sim::Signal* target;
  double operator()(double r, double t) const { return target ? (*target)(t) : r; }
};

// The residuals r_k = √h·(tracked − y_k) from analysis_from, then √(ρ·h)·u_k/u_max; or y_k alone.
template <typename T>
class ResidualWriter final : public loop::NullSink {
 public:
  ResidualWriter(const TuningScenario& s, Tracked tracked, double torque_max, T* residuals, int error_residuals,
                 bool write_measurement)
      : s_(s),
        tracked_(tracked),
        sqrt_h_(std::sqrt(s.sample_time)),
        sqrt_effort_(std::sqrt(s.effort_weight * s.sample_time) / torque_max),
        residuals_(residuals),
        error_residuals_(error_residuals),
        write_measurement_(write_measurement) {}

  void OnLoopSample(const loop::LoopSample<T>& v) {
    if (v.t < s_.analysis_from) return;
    if (write_measurement_) {
      residuals_[index_] = v.measurement;
    } else {
      residuals_[index_] = T(sqrt_h_) * (T(tracked_(v.reference, v.t)) - v.measurement);
      if (s_.effort_weight > 0.0) residuals_[error_residuals_ + index_] = T(sqrt_effort_) * v.output;
    }
    ++index_;
  }

 private:
  const TuningScenario& s_;
  Tracked tracked_;
  double sqrt_h_, sqrt_effort_;
  T* residuals_;
  int error_residuals_;
  bool write_measurement_;
  int index_ = 0;
};

// The response at every sample, and (5.83)–(5.87) of e and the controller's effort from analysis_from.
class ResponseRecorder final : public loop::NullSink {
 public:
  ResponseRecorder(const TuningScenario& s, Tracked tracked, TuningResponse& response)
      : s_(s), tracked_(tracked), response_(response) {}

  template <typename T>
  void OnLoopSample(const loop::LoopSample<T>& v) {
    const double tracked = tracked_(v.reference, v.t);
    if (v.t >= s_.analysis_from) {
      accumulator_.Add(v.t, tracked - ValueOf(v.measurement), ValueOf(v.output), s_.sample_time);
    }
    response_.t.push_back(v.t);
    response_.reference.push_back(tracked);
    response_.measurement.push_back(ValueOf(v.measurement));
    response_.command.push_back(ValueOf(v.command));
  }
  void Finish() { response_.performance = accumulator_.Result(); }

 private:
  const TuningScenario& s_;
  Tracked tracked_;
  TuningResponse& response_;
  metrics::PerformanceAccumulator accumulator_;
};

// One scenario's loop on one plant, with the residual writer and, when asked, the response recorder.
template <typename T, class Plant>
sim::SimulationOutcome RunLoop(const Plant& plant, BasicLoopController<T> controller, const TuningScenario& s,
                               const TuningLoopSetup& setup, loop::DrawworksBias<T> bias, typename Plant::State x,
                               typename Plant::Input u, T* residuals, TuningResponse* response,
                               bool write_measurement) {
  using Loop = loop::SpeedLoop<T, BasicLoopController<T>>;
  constexpr bool kVertical = TuningDriver<T, Plant>::kVertical;
  std::optional<Loop> top, draw;
  (kVertical ? draw : top).emplace(std::move(controller), s.sample_time);
  TuningDriver<T, Plant> driver(plant, s, setup.rig.params);
  const Tracked tracked{s.channels.Has(kTargetChannel) ? &ChannelOf(s, kTargetChannel) : nullptr};
  ResidualWriter<T> writer(s, tracked, setup.torque_max, residuals, ErrorResiduals(s), write_measurement);
  TuningResponse ignored;
  ResponseRecorder recorder(s, tracked, response ? *response : ignored);
  const sim::SimulationClock clock = ClockOf(s);
  auto run = [&](auto&... sinks) {
    loop::ClosedLoop<T, Plant, BasicLoopController<T>, BasicLoopController<T>, TuningDriver<T, Plant>,
                     std::remove_reference_t<decltype(sinks)>...>
        closed_loop(plant, driver, std::move(top), std::move(draw), bias, sinks...);
    const sim::SimulationOutcome outcome = sim::TrySimulate(plant, clock, closed_loop, x, u, kStateBound);
    closed_loop.Finish();
    return outcome;
  };
  if (residuals && response) return run(writer, recorder);
  if (residuals) return run(writer);
  return run(recorder);
}

// The scenario's controller with these tuned values, designed on the nominal rig at the scenario's
// pipe count; the controller's InputError for a gain it refuses.
template <typename T>
BasicLoopController<T> MakeScenarioController(const TuningLoopSetup& setup, const TuningScenario& s, const T* tuned) {
  model::RigConfig design_rig = setup.rig;
  design_rig.pipes = s.pipes;
  const LoopContext context = ContextOf(setup, s, design_rig);
  const GainValues<T> gains(setup.controller, setup.tuned, tuned);
  BasicLoopController<T> controller = MakeController(gains, context);
  if (!controller) throw InputError("tune: the controller type 'none' has nothing to tune");
  return controller;
}

// Runs the scenario's closed loop; a divergence (or a step out of the rig's envelope) is its outcome.
template <typename T>
sim::SimulationOutcome RunScenario(const TuningLoopSetup& setup, const TuningScenario& s, const T* tuned, T* residuals,
                                   TuningResponse* response, bool write_measurement = false) {
  BasicLoopController<T> controller = MakeScenarioController(setup, s, tuned);
  if (setup.kind == LoopKind::kVertical && setup.identified_sampled) {
    // The identified discrete model from rest, in deviations from its operating point: no gravity
    // compensation, as for the transfer function below.
    std::unique_ptr<model::SampledModel<T>> sampled;
    if constexpr (std::is_same_v<T, double>) {
      sampled = setup.identified_sampled();
    } else {
      sampled = setup.identified_sampled_jet();
    }
    const model::SampledSpeedPlant<T> plant(std::move(sampled), setup.identified_sample_time, s.dt, setup.identified_name);
    typename model::SampledSpeedPlant<T>::Input u{T(0.0), T(0.0), T(0.0)};
    return RunLoop<T>(plant, std::move(controller), s, setup, loop::DrawworksBias<T>{},
                      plant.RestingState(T(s.initial_position)), u, residuals, response, write_measurement);
  }
  if (setup.kind == LoopKind::kVertical && !setup.identified_denominator.empty()) {
    // The identified model, in deviations from its operating point: no gravity compensation.
    const model::LinearSpeedPlant<T> plant(setup.identified_numerator, setup.identified_denominator,
                                           setup.identified_name);
    typename model::LinearSpeedPlant<T>::Input u{T(0.0), T(0.0), T(0.0)};
    return RunLoop<T>(plant, std::move(controller), s, setup, loop::DrawworksBias<T>{},
                      plant.RestingState(T(s.initial_position)), u, residuals, response, write_measurement);
  }
  if (setup.kind == LoopKind::kVertical) {
    const auto plant = model::MakeHoistPlant<T>(PlantParams(setup, s), s.pipes, setup.ideal_actuator);
    const auto design = model::MakeHoistPlant<T>(setup.rig.params, s.pipes, setup.ideal_actuator);
    // Gravity compensation from the design model, not the true plant: under robust tuning the mass
    // error shows up as a load the loop must reject, as it would on the rig.
    loop::DrawworksBias<T> bias;
    if (setup.controller.feedforward) bias.model = &design;
    typename model::HoistPlant<T>::Input u{design.StaticMotorTorque(T(s.initial_position), T(0.0)), T(0.0), T(0.0)};
    return RunLoop<T>(plant, std::move(controller), s, setup, bias, plant.RestingState(T(s.initial_position), T(0.0)),
                      u, residuals, response, write_measurement);
  }
  const auto plant = MakeRotationalPlant<T>(setup, s);
  typename RotationalPlant<T>::Input u{T(0.0), T(0.0), T(0.0), T(0.0),
                                       s.on_bottom ? model::BitContact::kOnBottom : model::BitContact::kOffBottom};
  return RunLoop<T>(plant, std::move(controller), s, setup, loop::DrawworksBias<T>{},
                    RotationalPlant<T>::State::Zero(), u, residuals, response, write_measurement);
}

// The functor behind the residual model: copies of the setup and scenario, so the model owns its data.
struct ScenarioResiduals {
  TuningLoopSetup setup;
  TuningScenario scenario;
  bool measurement = false;  // write y_k (the sampled response) instead of √h·e_k
  std::shared_ptr<ResponseMemo> memo;
  template <typename T>
  bool operator()(const T* tuned, T* residuals) const {
    // Jacobian passes only: of the ⌈n/4⌉ passes of one evaluation, the one seeding the first
    // parameter. Residual-only trials are mostly rejected steps, which the outputs never need.
    bool record = false;
    if constexpr (!std::is_same_v<T, double>) record = memo && tuned[0].v.any();
    // A diverged point is a failed evaluation: the solver rejects the step (residual_model.h).
    if (!record) return static_cast<bool>(RunScenario<T>(setup, scenario, tuned, residuals, nullptr, measurement));
    // Reserved: the step loop then appends without reallocating.
    const size_t rows = static_cast<size_t>(std::llround(scenario.duration / scenario.sample_time)) + 1;
    TuningResponse response;
    for (std::vector<double>* v : {&response.t, &response.reference, &response.measurement, &response.command}) {
      v->reserve(rows);
    }
    if (!RunScenario<T>(setup, scenario, tuned, residuals, &response, measurement)) return false;
    std::vector<double> values;
    for (size_t i = 0; i < setup.tuned.size(); ++i) values.push_back(ValueOf(tuned[i]));
    memo->Record(std::move(values), std::move(response));
    return true;
  }
};

}  // namespace

loop::Channel ReferenceChannel(LoopKind kind) {
  return kind == LoopKind::kVertical ? loop::kHookSpeedReference : loop::kRotaryReference;
}

loop::Channel DisturbanceChannel(LoopKind kind) {
  return kind == LoopKind::kVertical ? loop::kVerticalDisturbance : loop::kRotationalDisturbance;
}

const sim::Signal& ChannelOf(const TuningScenario& s, const std::string& name) {
  static const sim::Signal kZero = sim::Signal::Constant(0.0);
  const int i = s.channels.Index(name);
  return i >= 0 ? s.channels.signals()[i] : kZero;
}

int NumTuningResiduals(const TuningScenario& s) {
  const int errors = ErrorResiduals(s);
  return s.effort_weight > 0.0 ? 2 * errors : errors;
}

void ResponseMemo::Record(std::vector<double> tuned, TuningResponse response) {
  std::lock_guard lock(mutex_);
  Entry e{std::move(tuned), std::move(response)};
  if (!first_) {
    first_ = std::move(e);
    return;
  }
  latest_.push_back(std::move(e));
  if (latest_.size() > kLatest) latest_.pop_front();
}

namespace {
// The solver works on p/scale and evaluates at (p/scale)·scale, which may differ from the job's p by
// an ulp: such a point is the same start.
bool SameValues(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > 4.0 * std::numeric_limits<double>::epsilon() * std::max(std::abs(a[i]), std::abs(b[i]))) {
      return false;
    }
  }
  return true;
}
}  // namespace

std::optional<TuningResponse> ResponseMemo::Find(const std::vector<double>& tuned) const {
  std::lock_guard lock(mutex_);
  for (auto it = latest_.rbegin(); it != latest_.rend(); ++it) {
    if (SameValues(it->tuned, tuned)) return it->response;
  }
  if (first_ && SameValues(first_->tuned, tuned)) return first_->response;
  return std::nullopt;
}

std::unique_ptr<ResidualModel> MakeTuningModel(const TuningLoopSetup& setup, const TuningScenario& scenario,
                                                        std::shared_ptr<ResponseMemo> memo) {
  if (setup.kind == LoopKind::kRotational && (scenario.mass_factor != 1.0 || scenario.friction_factor != 1.0)) {
    throw InputError("scenario '" + scenario.name +
                     "': mass/friction uncertainty factors apply to the vertical loop only");
  }
  const int residuals = NumTuningResiduals(scenario);
  if (residuals <= 0) throw InputError("scenario '" + scenario.name + "': analysis_from leaves no sample to tune on");
  ClockOf(scenario);
  return std::make_unique<ResidualModelOf<ScenarioResiduals>>(
      ScenarioResiduals{setup, scenario, false, std::move(memo)}, static_cast<int>(setup.tuned.size()), residuals);
}

std::unique_ptr<ResidualModel> MakeResponseModel(const TuningLoopSetup& setup, const TuningScenario& scenario) {
  TuningScenario s = scenario;
  s.analysis_from = 0.0;
  s.effort_weight = 0.0;
  return std::make_unique<ResidualModelOf<ScenarioResiduals>>(ScenarioResiduals{setup, s, true, nullptr},
                                                                      static_cast<int>(setup.tuned.size()),
                                                                      ErrorResiduals(s));
}

void CheckTuningController(const TuningLoopSetup& setup, const TuningScenario& scenario,
                           const std::vector<double>& tuned_values) {
  static_cast<void>(MakeScenarioController<double>(setup, scenario, tuned_values.data()));
}

TuningResponse SimulateTuningResponse(const TuningLoopSetup& setup, const TuningScenario& scenario,
                                      const std::vector<double>& tuned_values) {
  TuningResponse response;
  RunScenario<double>(setup, scenario, tuned_values.data(), nullptr, &response).ThrowIfDiverged();
  return response;
}

}  // namespace derrick::solvers
