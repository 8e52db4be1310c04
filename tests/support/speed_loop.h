#pragma once

// One closed speed loop for the controller tests: a plant, a controller with the LoopInput
// interface sampled through the library's loop::SpeedLoop, a reference r(t) with its rate, and the
// step-response figures the thesis's requirements use (5.2). Shared by the CPID, ADRC and SMC tests
// so that they measure alike.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "derrick/control/loop_input.h"
#include "derrick/loop/closed_loop.h"
#include "derrick/loop/speed_loop.h"
#include "derrick/model/torsional_plant.h"
#include "derrick/scalar.h"
#include "derrick/sim/simulator.h"

namespace derrick::testing {

struct Trace {
  std::vector<double> t, y, u, r;
  double Overshoot(double final) const {  // largest excursion beyond `final`, in the step's direction
    double worst = 0.0;
    for (double v : y) worst = std::max(worst, final > 0 ? v - final : final - v);
    return worst;
  }
  // Settling time: the last time |y − final| exceeds band·|final|.
  double SettlingTime(double final, double band) const {
    double ts = 0.0;
    for (size_t i = 0; i < y.size(); ++i) {
      if (std::abs(y[i] - final) > band * std::abs(final)) ts = t[i];
    }
    return ts;
  }
  double RiseTime(double final) const {  // 10 % → 90 % of final
    double t10 = -1, t90 = -1;
    for (size_t i = 0; i < y.size(); ++i) {
      if (t10 < 0 && y[i] / final >= 0.1) t10 = t[i];
      if (t90 < 0 && y[i] / final >= 0.9) t90 = t[i];
    }
    return t90 - t10;
  }
};

/// The reference shaping of 5.3 and 9.5, VSL·ωn²/(s² + 2ωn·s + ωn²), ξ = 1:
/// r(t) = VSL·(1 − (1 + ωn·t)·e^(−ωn·t)), ṙ = VSL·ωn²·t·e^(−ωn·t).
inline auto ShapedReference(double vsl, double wn = 100.0) {
  return [=](double t, double& r, double& rate) {
    const double e = std::exp(-wn * t);
    r = vsl * (1.0 - (1.0 + wn * t) * e);
    rate = vsl * wn * wn * t * e;
  };
}

inline auto StepReference(double value, double at = 0.0) {
  return [=](double t, double& r, double& rate) {
    r = t >= at ? value : 0.0;
    rate = 0.0;
  };
}

/// Runs the loop: the controller every `sample_time`, the plant at dt = min(sample_time, 1e-5).
/// The speed is x[3] (the hoist's hook speed, the torsional plant's top-drive speed). Records y,
/// u and r every `record_interval` (0: every sample).
template <class Plant, class Controller, class ReferenceFn>
Trace RunSpeedLoop(const Plant& plant, Controller& c, ReferenceFn reference, typename Plant::State x,
                   typename Plant::Input u, double duration, double sample_time, double record_interval = 0.0) {
  // The plant's inputs stay as the test set them; only the reference moves.
  struct Driver {
    ReferenceFn reference;
    double r = 0, rate = 0;
    void Exogenous(double, typename Plant::Input&) {}
    void BeforeSample(double t, const typename Plant::State&, typename Plant::Input&) { reference(t, r, rate); }
    double Reference(loop::LoopKind) const { return r; }
    std::optional<double> ReferenceRate(loop::LoopKind) const { return rate; }
  } driver{reference};
  struct Recorder : loop::NullSink {
    int64_t record_every;
    Trace trace;
    int64_t samples = 0;
    void OnLoopSample(const loop::LoopSample<double>& s) {
      if (samples++ % record_every != 0) return;
      trace.t.push_back(s.t);
      trace.y.push_back(s.measurement);
      trace.u.push_back(s.command);
      trace.r.push_back(s.reference);
    }
  } recorder{{}, record_interval > 0 ? std::max<int64_t>(1, std::llround(record_interval / sample_time)) : 1};
  // The speed is x[3]: the hoist's hook speed, the torsional plant's top-drive speed.
  using Loop = loop::SpeedLoop<double, Controller&>;
  constexpr bool kHoist = loop::PlantTraits<Plant>::kHasHoist;
  std::optional<Loop> top, draw;
  (kHoist ? draw : top).emplace(c, sample_time);
  loop::ClosedLoop<double, Plant, Controller&, Controller&, Driver, Recorder> closed_loop(
      plant, driver, std::move(top), std::move(draw), loop::DrawworksBias<double>{}, recorder);
  const double dt = std::min(sample_time, 1e-5);
  sim::Simulate(plant, sim::MakeClock(dt, duration, sample_time, sample_time, "test"), closed_loop, x, u, 1e9);
  return recorder.trace;
}

/// The field string the rotational controller tests run on: 100 pipes, 2 sections with the thirds
/// split of (3.53)–(3.54) (the inertias of the ranges (5.56)), ideal actuator, off bottom by input.
inline model::TorsionalPlant<double> FieldTorsionalTestPlant() {
  model::StringOptions so;
  so.pipes = 100;
  so.elements = 1;
  so.split = model::InertiaSplit::kThirds;
  return model::MakeTorsionalPlant<double>(model::FieldRig(), so, model::BitEndOptions{}, true);
}

}  // namespace derrick::testing
