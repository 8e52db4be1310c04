// derrick::identification through its installed headers and library only: the first-order system
// y(t) = 0.9·y(t−1) + 0.5·u(t−1), i.e. B = 0.5, F = 1 − 0.9·q⁻¹ (nb = 1, nf = 1, nk = 1), driven by
// a random binary input and simulated here (not with derrick), then identified twice:
// - ARX on the noise-free output, whose regression is then exact;
// - the output-error fit (Levenberg–Marquardt through derrick::solvers) on the output with white
//   measurement noise, which ARX would fit with a biased pole.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <derrick/identification/arx.h>
#include <derrick/identification/oe_fit.h>

#include "check.h"

using consumer::Check;
namespace id = derrick::identification;

int main() {
  constexpr double kB = 0.5, kF = -0.9;
  constexpr int kSamples = 400;
  // std::mt19937's sequence is fixed by the standard; the distributions are not, so the bits are
  // mapped by hand and the data are the same with every standard library.
  std::mt19937 bits(7);
  std::vector<double> u(kSamples), y(kSamples), noisy(kSamples);
  for (int t = 0; t < kSamples; ++t) {
    u[t] = (bits() & 1u) ? 1.0 : -1.0;
    y[t] = t == 0 ? 0.0 : -kF * y[t - 1] + kB * u[t - 1];
    noisy[t] = y[t] + 0.05 * (2.0 * bits() / 4294967295.0 - 1.0);  // uniform in ±0.05, std 0.029
  }
  const id::OeOrders orders{/*nb=*/1, /*nf=*/1, /*nk=*/1};

  // Noise-free: the ARX regression has an exact solution, found to round-off by one QR.
  const id::OeModel arx = id::FitArx(orders, u, y, /*sample_time=*/1.0);
  std::printf("arx: b1 = %.12f, f1 = %.12f\n", arx.b.at(0), arx.f.at(0));
  Check(std::abs(arx.b.at(0) - kB) < 1e-9 && std::abs(arx.f.at(0) - kF) < 1e-9, "ARX recovers B and F exactly");

  // Noisy: y has a standard deviation of 1.15 (0.5/√(1 − 0.81)) against noise of 0.029, and the
  // asymptotic standard errors of b1 and f1 over 400 samples are about 6e-4 (σ²/(N·E[ψ²]), ψ the
  // output's sensitivities): 0.005 is eight of them, and far below the error of a wrong fit.
  const id::OeFitResult oe = id::FitOe(orders, {{u, noisy}}, 1.0);
  std::printf("oe:  b1 = %.6f, f1 = %.6f, cost %.4g, %s\n", oe.model.b.at(0), oe.model.f.at(0), oe.final_cost,
              oe.termination.c_str());
  Check(oe.status == derrick::solvers::SolverStatus::kConverged, "OE fit converges");
  Check(oe.stable, "OE model is stable");
  Check(std::abs(oe.model.b.at(0) - kB) < 0.005 && std::abs(oe.model.f.at(0) - kF) < 0.005, "OE recovers B and F to 0.005");
  // At the optimum the residual is the noise: a cost of 400·0.05²/3 = 0.333, whose sampling
  // standard deviation is 0.015 (uniform noise: var(n²) = a⁴·4/45).
  Check(oe.final_cost > 0.28 && oe.final_cost < 0.39, "OE cost is the noise energy");
  return consumer::Finish("identification_consumer");
}
