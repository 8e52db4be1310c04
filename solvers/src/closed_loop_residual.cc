// The closed speed loop of a tuning scenario, templated on the scalar so that Ceres differentiates
// the whole simulation with respect to the gains (DESIGN.md §3–4). This translation unit holds the
// Jet instantiation of every controller (lib/loop's factory) and both plants; keep it the only one.

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "derrick/input_error.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/sim/simulator.h"
#include "derrick/loop/controller_factory.h"
#include "derrick/loop/envelope_check.h"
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

// Runs the loop; writes residuals (if not null) and the response (if not null).
template <typename T, class Plant>
class TuningLoop final {
 public:
  using State = typename Plant::State;
  using Input = typename Plant::Input;

  TuningLoop(const Plant& plant, BasicLoopController<T> controller, const TuningScenario& s, double torque_max,
             const model::HoistPlant<T>* feedforward, T* residuals, int error_residuals, TuningResponse* response,
             bool write_measurement, const model::RigParams& envelope)
      : plant_(plant),
        max_speed_(kRunawayFactor * (std::is_same_v<Plant, model::HoistPlant<T>> ? envelope.max_hook_speed
                                                                                     : envelope.max_rotary_speed)),
        top_travel_limit_(envelope.top_travel_limit),
        loop_(std::move(controller), s.sample_time),
        s_(s),
        reference_(ChannelOf(s, ReferenceChannel(kKind))),
        disturbance_(ChannelOf(s, DisturbanceChannel(kKind))),
        hook_speed_(ChannelOf(s, loop::kHookSpeed)),
        rock_stiffness_(ChannelOf(s, loop::kRockStiffness)),
        target_(s.channels.Has(kTargetChannel) ? &ChannelOf(s, kTargetChannel) : nullptr),
        h_(s.sample_time),
        sqrt_h_(std::sqrt(s.sample_time)),
        sqrt_effort_(std::sqrt(s.effort_weight * s.sample_time) / torque_max),
        feedforward_(feedforward),
        residuals_(residuals),
        error_residuals_(error_residuals),
        response_(response),
        write_measurement_(write_measurement) {}

  void Exogenous(int64_t, double t, Input& u) {
    u.disturbance = T(disturbance_(t));
    if constexpr (!std::is_same_v<Plant, model::HoistPlant<T>>) {
      u.hook_speed = T(hook_speed_(t));
      u.rock_stiffness = T(rock_stiffness_(t));
    }
  }

  void Sample(int64_t, double t, const State& x, Input& u) {
    const double r = reference_(t);
    const T& y = x[3];  // hook speed [τA τ̇A x v], top-drive speed [τA τ̇A φr ωr …]
    // Outside the rig's envelope (issue 13, item 14) the gains are no candidate, however low the
    // ISE: the step that led here is rejected (a DivergenceError is a failed evaluation).
    if (std::abs(ValueOf(y)) > max_speed_) {
      throw DivergenceError("the speed reached " + std::to_string(ValueOf(y)) + ", beyond the rig's maximum " +
                                std::to_string(max_speed_) + " (envelope)",
                            t, "speed");
    }
    if constexpr (std::is_same_v<Plant, model::HoistPlant<T>>) {
      if (ValueOf(x[2]) < top_travel_limit_) {
        throw DivergenceError("the hook rose above the top travel limit (envelope)", t, "hook_position");
      }
    }
    const T torque = plant_.actuator().Output(x[0], u.motor_command);
    // Gravity compensation from the design model, not the true plant: under robust tuning the mass
    // error shows up as a load the loop must reject, as it would on the rig.
    const T bias = feedforward_ ? feedforward_->StaticMotorTorque(x[2], T(0.0)) : T(0.0);
    u.motor_command = loop_.Sample(r, y, torque, bias);
    const T& command = loop_.output();
    if (t >= s_.analysis_from) {
      if (residuals_ && write_measurement_) {
        residuals_[index_] = y;
      } else if (residuals_) {
        residuals_[index_] = T(sqrt_h_) * (T(Tracked(r, t)) - y);
        if (s_.effort_weight > 0.0) residuals_[error_residuals_ + index_] = T(sqrt_effort_) * command;
      }
      ++index_;
      if (response_) accumulator_.Add(t, Tracked(r, t) - ValueOf(y), ValueOf(command), h_);
    }
    if (response_) {
      response_->t.push_back(t);
      response_->reference.push_back(Tracked(r, t));
      response_->measurement.push_back(ValueOf(y));
      response_->command.push_back(ValueOf(u.motor_command));
    }
  }

  void Log(int64_t, double, const State&, const Input&) {}

  // What y should follow: the reference, or the target response when the scenario has one.
  double Tracked(double r, double t) const { return target_ ? (*target_)(t) : r; }

  void Finish() {
    if (response_) response_->performance = accumulator_.Result();
  }

 private:
  const Plant& plant_;
  double max_speed_, top_travel_limit_;
  loop::SpeedLoop<T, BasicLoopController<T>> loop_;
  static constexpr LoopKind kKind =
      std::is_same_v<Plant, model::HoistPlant<T>> ? LoopKind::kVertical : LoopKind::kRotational;
  const TuningScenario& s_;
  // The channels, resolved once: Exogenous runs every plant step.
  const sim::Signal &reference_, &disturbance_, &hook_speed_, &rock_stiffness_;
  const sim::Signal* target_;
  double h_, sqrt_h_, sqrt_effort_;
  const model::HoistPlant<T>* feedforward_;
  T* residuals_;
  int error_residuals_;
  TuningResponse* response_;
  bool write_measurement_;
  int index_ = 0;
  metrics::PerformanceAccumulator accumulator_;
};

// Runs the scenario's closed loop; a divergence (or a step out of the rig's envelope) is its outcome.
template <typename T>
sim::SimulationOutcome RunScenario(const TuningLoopSetup& setup, const TuningScenario& s, const T* tuned, T* residuals,
                                   TuningResponse* response, bool write_measurement = false) {
  // The controller is designed on the nominal rig at this scenario's pipe count.
  model::RigConfig design_rig = setup.rig;
  design_rig.pipes = s.pipes;
  const LoopContext context = ContextOf(setup, s, design_rig);
  const GainValues<T> gains(setup.controller, setup.tuned, tuned);
  BasicLoopController<T> controller = MakeController(gains, context);
  if (!controller) throw InputError("tune: the controller type 'none' has nothing to tune");
  const sim::SimulationClock clock = ClockOf(s);
  const int errors = ErrorResiduals(s);
  if (setup.kind == LoopKind::kVertical) {
    const auto plant = model::MakeHoistPlant<T>(PlantParams(setup, s), s.pipes, setup.ideal_actuator);
    const auto design = model::MakeHoistPlant<T>(setup.rig.params, s.pipes, setup.ideal_actuator);
    using Plant = model::HoistPlant<T>;
    TuningLoop<T, Plant> loop(plant, std::move(controller), s, setup.torque_max,
                              setup.controller.feedforward ? &design : nullptr, residuals, errors, response,
                              write_measurement, setup.rig.params);
    typename Plant::State x = plant.RestingState(T(s.initial_position), T(0.0));
    typename Plant::Input u{design.StaticMotorTorque(T(s.initial_position), T(0.0)), T(0.0), T(0.0)};
    const sim::SimulationOutcome outcome = sim::TrySimulate(plant, clock, loop, x, u, kStateBound);
    loop.Finish();
    return outcome;
  } else {
    const auto plant = MakeRotationalPlant<T>(setup, s);
    using Plant = RotationalPlant<T>;
    TuningLoop<T, Plant> loop(plant, std::move(controller), s, setup.torque_max, nullptr, residuals, errors, response,
                              write_measurement, setup.rig.params);
    typename Plant::State x = Plant::State::Zero();
    typename Plant::Input u{T(0.0), T(0.0), T(0.0), T(0.0),
                            s.on_bottom ? model::BitContact::kOnBottom : model::BitContact::kOffBottom};
    const sim::SimulationOutcome outcome = sim::TrySimulate(plant, clock, loop, x, u, kStateBound);
    loop.Finish();
    return outcome;
  }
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

TuningResponse SimulateTuningResponse(const TuningLoopSetup& setup, const TuningScenario& scenario,
                                      const std::vector<double>& tuned_values) {
  TuningResponse response;
  RunScenario<double>(setup, scenario, tuned_values.data(), nullptr, &response).ThrowIfDiverged();
  return response;
}

}  // namespace derrick::solvers
