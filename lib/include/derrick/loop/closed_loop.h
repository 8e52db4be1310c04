#pragma once

// The closed loop of derrick, once for every job and every scalar: a plant, its speed loops (the
// top drive on the string, the drawworks on the hoist), a driver that sets the plant's exogenous
// inputs and the loops' references, and sinks that observe. simulate's cases (CaseDriver and the
// SignalLog, metrics and stick-slip sinks of case_loop.h), tune's residuals (a scenario driver with
// the rig's envelope, the residual writer and the response recorder in solvers), the prototype log
// generator, the controller benchmark and the controller tests are each a driver and some sinks
// around this one class, so a gain set, a reference and a measured torque mean the same thing in
// all of them.
//
// Per controller sample, in this order (the order of (5.1)'s sampled loop):
//   1. driver.BeforeSample(t, x, u): the operator chain, latched switches, manipulated inputs;
//   2. the top-drive loop: r, y = the top-drive speed, the measured top-drive torque, no bias;
//   3. the drawworks loop: r, y = the hook speed, the measured drawworks torque, the bias;
//   4. driver.AfterLoops(t, x, u), where the driver has one (the emergency stops act on the commands);
//   5. every sink's OnSample(t, x, u).
// Between samples the commands are held; every plant step calls driver.Exogenous(t, u), every
// logged row every sink's OnLog(t, x, u).

#include <cstdint>
#include <optional>
#include <tuple>
#include <utility>

#include "derrick/loop/controller_config.h"
#include "derrick/loop/loop_driver.h"
#include "derrick/loop/plant_channels.h"
#include "derrick/loop/speed_loop.h"
#include "derrick/model/hoist_plant.h"

namespace derrick::loop {

/// What a sink sees of one loop at one controller sample.
template <typename T>
struct LoopSample {
  LoopKind kind;
  double t;          ///< s
  double reference;  ///< r, rad/s or m/s
  const T& measurement;  ///< y, rad/s or m/s
  const T& output;       ///< the controller's effort, without the bias, N·m
  const T& command;      ///< bias + output, the motor command, N·m
};

/// A sink that observes nothing; a sink derives from it and defines what it needs:
/// OnLoopSample(const LoopSample<T>&) per loop and sample, OnSample(t, x, u) per sample after the
/// loops, OnLog(t, x, u) per logged row, Finish() at the end.
struct NullSink {
  template <typename T>
  void OnLoopSample(const LoopSample<T>&) {}
  template <class State, class Input>
  void OnSample(double, const State&, const Input&) {}
  template <class State, class Input>
  void OnLog(double, const State&, const Input&) {}
  void Finish() {}
};

/// The drawworks loop's feed-forward: gravity compensation, the static motor torque of (3.19) at
/// the current hook position on a model (the plant's own, or the design model a robust tune
/// compensates with), or a constant holding torque.
template <typename T>
struct DrawworksBias {
  const model::HoistPlant<T>* model = nullptr;
  double constant = 0.0;  ///< N·m, when there is no model
  T At(const T& hook_position) const {
    return model ? model->StaticMotorTorque(hook_position, T(0.0)) : T(constant);
  }
};

template <typename T, class Plant, class TopController, class DrawController, class Driver, class... Sinks>
  requires LoopDriver<Driver, Plant>
class ClosedLoop final {
 public:
  using Traits = PlantTraits<Plant>;
  using State = typename Plant::State;
  using Input = typename Plant::Input;
  using TopLoop = SpeedLoop<T, TopController>;
  using DrawLoop = SpeedLoop<T, DrawController>;

  /// An empty loop stays open: its command is the driver's.
  ClosedLoop(const Plant& plant, Driver& driver, std::optional<TopLoop> top, std::optional<DrawLoop> draw,
             DrawworksBias<T> bias, Sinks&... sinks)
      : plant_(plant), driver_(driver), top_(std::move(top)), draw_(std::move(draw)), bias_(bias), sinks_(sinks...) {}

  void Exogenous(int64_t, double t, Input& u) { driver_.Exogenous(t, u); }

  void Sample(int64_t, double t, const State& x, Input& u) {
    driver_.BeforeSample(t, x, u);
    if constexpr (Traits::kHasString) {
      if (top_) {
        const double r = driver_.Reference(LoopKind::kRotational);
        const T& y = x[Traits::TopDriveSpeedIndex(plant_)];
        Traits::TopCommand(u) = top_->Sample(r, y, Traits::TopTorque(plant_, x, u), T(0.0),
                                             driver_.ReferenceRate(LoopKind::kRotational));
        Notify(LoopSample<T>{LoopKind::kRotational, t, r, y, top_->output(), top_->command()});
      }
    }
    if constexpr (Traits::kHasHoist) {
      if (draw_) {
        const double r = driver_.Reference(LoopKind::kVertical);
        const T& y = x[Traits::HookSpeedIndex(plant_)];
        const T bias = bias_.At(Traits::HookPosition(x));
        *Traits::DrawworksCommand(u) =
            draw_->Sample(r, y, Traits::DrawTorque(plant_, x, u), bias, driver_.ReferenceRate(LoopKind::kVertical));
        Notify(LoopSample<T>{LoopKind::kVertical, t, r, y, draw_->output(), draw_->command()});
      }
    }
    // A driver may act on the commands the loops computed (an emergency stop zeroes the torque).
    if constexpr (requires { driver_.AfterLoops(t, x, u); }) driver_.AfterLoops(t, x, u);
    std::apply([&](auto&... s) { (s.OnSample(t, x, u), ...); }, sinks_);
  }

  void Log(int64_t, double t, const State& x, const Input& u) {
    std::apply([&](auto&... s) { (s.OnLog(t, x, u), ...); }, sinks_);
  }

  void Finish() {
    std::apply([](auto&... s) { (s.Finish(), ...); }, sinks_);
  }

  const std::optional<TopLoop>& top() const { return top_; }
  const std::optional<DrawLoop>& draw() const { return draw_; }
  std::optional<TopLoop>& top() { return top_; }
  std::optional<DrawLoop>& draw() { return draw_; }
  const Plant& plant() const { return plant_; }

 private:
  void Notify(const LoopSample<T>& s) {
    std::apply([&](auto&... sink) { (sink.OnLoopSample(s), ...); }, sinks_);
  }

  const Plant& plant_;
  Driver& driver_;
  std::optional<TopLoop> top_;
  std::optional<DrawLoop> draw_;
  DrawworksBias<T> bias_;
  std::tuple<Sinks&...> sinks_;
};

}  // namespace derrick::loop
