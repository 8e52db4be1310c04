// Issue 18 item 4: thesis Table 10.1 case 2, the prototype's open loop (10.4.2). Derrick's
// prototype hoist has no friction, so from the torque above the holding torque to the hook speed it
// integrates: M·v̇ = −(n/r)·RG·Δτ ((3.19) with (3.2)), a pole at z = 1. An OE model with that pole
// held (known_poles) and an output offset (the integrator's unknown initial speed) fits the
// simulated case-2 log, and its integrator gain is the prototype model's −n·RG/(r·M).

#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/model/rig_params.h"
#include "identify/prototype_logs.h"

namespace derrick::app {
namespace {

namespace id = identification;

// The first `n` samples, or those from `n` on, with their means removed (the example's detrend).
std::vector<double> Segment(const std::vector<double>& v, size_t from, size_t to) {
  std::vector<double> s(v.begin() + static_cast<long>(from), v.begin() + static_cast<long>(to));
  const double mean = std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(s.size());
  for (double& x : s) x -= mean;
  return s;
}

TEST_CASE("Table 10.1 case 2: OE with the integrator held fits the open-loop prototype log, its gain is the model's",
          "[identification][prototype][app]") {
  PrototypeLogSpec spec;
  spec.experiment_case = 2;
  spec.seed = 2;
  const io::Dataset log = GeneratePrototypeLog(spec);
  const std::vector<double>& u = log.Find("motor_torque_reference").values;
  const std::vector<double>& y = log.Find("hook_speed").values;
  const size_t split = static_cast<size_t>(60.0 / log.sample_time);  // 60 s estimation, 40 s validation
  const id::Experiment est{Segment(u, 0, split), Segment(y, 0, split)};
  const id::Experiment val{Segment(u, split, u.size()), Segment(y, split, y.size())};

  id::OeFitOptions o;
  o.known_poles = {1.0};
  o.estimate_offset = true;
  o.starts = 2;
  const id::OeFitResult fit = id::FitOe(id::OeOrders{2, 2, 1}, {est}, log.sample_time, o);
  const id::OeModel& m = fit.model;
  // The target (the thesis's laboratory case 2 reached 89–93 %); the noise of 2e-4 m/s on a
  // speed of about 5e-3 m/s RMS bounds it near 96 %.
  const double validation = id::FitPercent(val.y, id::SimulateModel(m, val.u));
  INFO("validation fit " << validation << " %");
  CHECK(validation >= 90.0);
  REQUIRE(m.f.size() == 2);
  CHECK(1.0 + m.f[0] + m.f[1] == Approx(0.0).margin(1e-12));  // the pole at z = 1 held: F(1) = 0

  // The integrator's gain jω·G(e^{jωh}) inside the excitation band (0.05–0.5 Hz), where the
  // actuator (300 rad/s) and the sampling (ωh ≈ 0.01) leave it at its low-frequency value. Not B(1)
  // over F̃(1): the fit may place a pole and a zero near z = 1 that cancel, which leaves G in the
  // band unchanged but makes that ratio 0/0.
  const auto gain_at = [&](double hz) {
    const double w = 2.0 * M_PI * hz;
    const std::complex<double> zi = std::exp(std::complex<double>(0.0, -w * log.sample_time));  // z⁻¹
    std::complex<double> num = 0.0, den = 1.0, zk = 1.0;
    for (int k = 0; k < m.orders.nk; ++k) zk *= zi;
    for (double b : m.b) num += b * zk, zk *= zi;
    zk = zi;
    for (double f : m.f) den += f * zk, zk *= zi;
    return std::complex<double>(0.0, w) * num / den;
  };
  const std::complex<double> low = gain_at(0.1), high = gain_at(0.4);
  const double identified = low.real();
  CHECK(std::abs(low.imag()) < 0.02 * std::abs(low.real()));  // a pure integrator: jω·G real
  CHECK(high.real() == Approx(low.real()).epsilon(0.02));      // and flat over the band
  // The prototype model at the start (the hook moves a few centimetres in the record).
  model::RigParams p = model::PrototypeRig();
  p.m_top = spec.load_mass;
  const model::HoistPlant<double> plant = model::MakeHoistPlant<double>(p, 0.0);
  const model::HookLoad<double> load = plant.motion().LoadAt(-3.0 * 0.3048);
  const double analytic = -plant.motion().hook().lines * plant.gear_ratio() / (load.drum.radius * load.equivalent_mass);
  INFO("integrator gain: identified " << identified << ", prototype model " << analytic << " (m/s^2)/(N.m)");
  CHECK(identified == Approx(analytic).epsilon(0.02));
}

}  // namespace
}  // namespace derrick::app
