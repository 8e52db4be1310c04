#include "derrick/identification/duffing_oscillator.h"

#include <cmath>
#include <random>
#include <string>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/sim/rk4.h"

namespace derrick::identification {
namespace {

// The oscillator in the plant concept of sim/rk4.h: state [x, ẋ], input the force.
struct DuffingPlant {
  using State = Eigen::Vector2d;
  using Input = double;
  double mass, damping, stiffness, cubic;
  int num_states() const { return 2; }
  void CalcDerivatives(const State& s, const Input& u, State& ds) const {
    ds(0) = s(1);
    ds(1) = (u - damping * s(1) - stiffness * s(0) - cubic * s(0) * s(0) * s(0)) / mass;
  }
};

}  // namespace

DuffingRecord SimulateDuffing(const DuffingSpec& s) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) throw InputError(std::string("Duffing oscillator: ") + what + " must be > 0");
  };
  positive(s.mass, "mass");
  positive(s.sample_time, "sample_time");
  positive(s.rms, "rms");
  if (s.samples < 2 || s.substeps < 1) throw InputError("Duffing oscillator: samples >= 2 and substeps >= 1 expected");
  const double nyquist = 0.5 / s.sample_time;
  if (!(s.f_low > 0.0 && s.f_low < s.f_high && s.f_high < nyquist)) {
    throw InputError("Duffing oscillator: the band must satisfy 0 < f_low < f_high < " + std::to_string(nyquist) +
                     " Hz (Nyquist)");
  }
  if (!(s.noise >= 0.0)) throw InputError("Duffing oscillator: noise must be >= 0");

  // Random-phase multisine on the record's frequency grid (a whole number of periods over it).
  std::mt19937 gen(s.seed);
  const double duration = s.samples * s.sample_time;
  const int k_low = std::max(1, static_cast<int>(std::ceil(s.f_low * duration)));
  const int k_high = static_cast<int>(std::floor(s.f_high * duration));
  std::vector<double> phases;
  for (int k = k_low; k <= k_high; ++k) phases.push_back(2.0 * M_PI * (static_cast<double>(gen()) / 4294967296.0));
  DuffingRecord r;
  r.u.assign(s.samples, 0.0);
  for (int t = 0; t < s.samples; ++t) {
    double v = 0.0;
    for (size_t i = 0; i < phases.size(); ++i) {
      v += std::cos(2.0 * M_PI * (k_low + static_cast<double>(i)) * t / s.samples + phases[i]);
    }
    r.u[t] = v;
  }
  double power = 0.0;
  for (double v : r.u) power += v * v;
  const double gain = s.rms / std::sqrt(power / s.samples);
  for (double& v : r.u) v *= gain;

  const DuffingPlant plant{s.mass, s.damping, s.stiffness, s.cubic};
  sim::Rk4<DuffingPlant> rk4(2);
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  std::normal_distribution<double> noise(0.0, 1.0);
  r.y.resize(s.samples);
  r.y_clean.resize(s.samples);
  const double h = s.sample_time / s.substeps;
  for (int t = 0; t < s.samples; ++t) {
    r.y_clean[t] = x(0);  // sampled at t·Ts, before the input u(t) acts
    r.y[t] = x(0) + s.noise * noise(gen);
    for (int j = 0; j < s.substeps; ++j) rk4.Step(plant, r.u[t], h, x);
  }
  return r;
}

}  // namespace derrick::identification
