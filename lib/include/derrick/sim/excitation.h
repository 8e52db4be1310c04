#pragma once

// Excitation signals and sensor models for identification experiments (thesis 10.4.2): what a
// test engineer injects into the rig to log it, and what the logging chain does to the truth.
//
//   // Case 1 of 10.4.2: a speed reference that excites 0.05–0.5 Hz evenly, low crest factor.
//   const sim::Multisine ms = sim::SchroederMultisine(/*f0=*/0.05, /*f1=*/0.5, /*components=*/10,
//                                                     /*peak=*/0.02, /*period=*/20.0);
//   const double r = ms(t);
//   // The encoder and its noise: quantised to 1e-4 m/s, Gaussian noise of 2e-5 m/s, seeded.
//   const std::vector<double> logged = sim::Measure(truth, {2e-5, 1e-4, 7});

#include <cstdint>
#include <string>
#include <vector>

namespace derrick::sim {

/// A sum of sines y(t) = offset + Σ a_k·sin(2π f_k t + φ_k). Evaluation is const and allocation-free.
struct Multisine {
  std::vector<double> frequencies_hz, amplitudes, phases_rad;
  double offset = 0.0;
  double operator()(double t) const;
};

/// Equal-amplitude components on the harmonics of 1/period that fall in [f0, f1] (at most
/// `components` of them, spread evenly), with Schroeder's phases φ_k = −π·k·(k−1)/K, which keep
/// the crest factor low (a sum of K aligned sines peaks at K times one). The amplitudes are scaled
/// so that the signal's peak over one period is `peak`. A whole number of periods in the record
/// makes the spectrum leak-free. Throws InputError for f0 ≤ 0, f1 < f0, period ≤ 0, components < 1,
/// peak ≤ 0, or no harmonic of 1/period in [f0, f1].
Multisine SchroederMultisine(double f0_hz, double f1_hz, int components, double peak, double period);

/// The logging chain of a sensor: additive Gaussian noise (standard deviation, in the signal's
/// unit), then quantisation to `resolution` (0: none), from a seeded generator (reproducible).
struct SensorModel {
  double noise_std = 0.0;
  double resolution = 0.0;
  uint32_t seed = 1;
};

/// The logged samples of `truth` through `sensor`. Throws InputError for a negative noise or resolution.
std::vector<double> Measure(const std::vector<double>& truth, const SensorModel& sensor);

}  // namespace derrick::sim
