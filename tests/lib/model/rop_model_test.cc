// The Bourgoyne–Young model (3.37) and its optimum WOB (3.38) against hand computations, and the
// bit-run economics against numerical integration and a brute-force optimum.

#include <cmath>

#include "derrick/model/rop_model.h"
#include "derrick/units/units.h"

#include <catch2/catch.hpp>

namespace derrick::model {
namespace {

TEST_CASE("Bourgoyne-Young ROP (3.37) equals the product of Table 3.1's factors computed by hand", "[model][rop]") {
  BourgoyneYoungCoefficients c;
  c.a = {1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4};
  const BourgoyneYoungNormals n;
  BitConditions<double> x{25.0 * units::kKiloPoundForce, 120.0 * units::kRpm, 0.3};
  x.depth = 8000.0 * units::kFoot;
  x.bit_diameter = 8.5 * units::kInch;
  x.pore_gradient = 10.0 * 119.826427316897;
  x.ecd = 10.5 * 119.826427316897;
  x.jet_force = 1200.0 * units::kPoundForce;
  // By hand, in oilfield units: W/d = 25/8.5 = 2.941 klb/in.
  const double f1 = std::exp(2.303 * 1.2), f2 = std::exp(2.303 * 1e-4 * (10000.0 - 8000.0)),
               f3 = std::exp(2.303 * 2e-4 * std::pow(8000.0, 0.69) * (10.0 - 9.0)),
               f4 = std::exp(2.303 * 5e-5 * 8000.0 * (10.0 - 10.5)), f5 = std::pow((25.0 / 8.5) / 4.0, 1.1),
               f6 = std::pow(120.0 / 100.0, 0.6), f7 = std::exp(-0.5 * 0.3), f8 = std::pow(1.2, 0.4);
  const double ft_per_h = f1 * f2 * f3 * f4 * f5 * f6 * f7 * f8;
  CHECK(BourgoyneYoungRop(c, n, x) / units::kFeetPerHour == Approx(ft_per_h).epsilon(1e-12));
  // The thesis's Appendix A coefficients at 10 000 ft, normal pressure, 4 klb/in, 100 rpm, 1000 lbf,
  // no wear: only f1 is left, 10^3.91 ≈ 8.1e3 ft/h (the printed a1 describes a very soft formation).
  BitConditions<double> normal{4.0 * 8.5 * units::kKiloPoundForce, 100.0 * units::kRpm};
  normal.depth = 10000.0 * units::kFoot;
  CHECK(BourgoyneYoungRop(BourgoyneYoungCoefficients{}, n, normal) / units::kFeetPerHour ==
        Approx(std::exp(2.303 * 3.91)).epsilon(1e-12));
  // No drilling below the threshold.
  BourgoyneYoungNormals with_threshold;
  with_threshold.threshold_klb_in = 3.0;
  CHECK(BourgoyneYoungRop(c, with_threshold, x) == 0.0);
}

TEST_CASE("(3.38) is the minimum of the cost per foot over WOB and RPM", "[model][rop]") {
  BourgoyneYoungCoefficients c;
  c.a = {1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4};
  BourgoyneYoungNormals n;
  n.threshold_klb_in = 0.5;
  ToothWearModel w;  // H1 = 1.84 > a6, so the RPM optimum is interior
  const DrillingCosts k;
  const double expected = OptimumWobPerDiameter(c, w.h1, w.max_wob_per_diameter, n.threshold_klb_in);
  // By hand: (1.1·1.84·7 + 0.6·0.5)/(1.1·1.84 + 0.6) = 14.468/2.624.
  CHECK(expected == Approx((1.1 * 1.84 * 7.0 + 0.6 * 0.5) / (1.1 * 1.84 + 0.6)).epsilon(1e-14));
  // Brute force: a fine grid over W/d, and for each the best N by golden-section search (the cost
  // is unimodal in N when H1 > a6).
  const auto cost_at = [&](double wd, double rpm) {
    BitConditions<double> x{wd * 8.5 * units::kKiloPoundForce, rpm * units::kRpm};
    return CostPerMetre(k, BitRunAt(c, n, w, x));
  };
  double best = 1e300, best_w = 0.0;
  for (double wd = 0.6; wd < 6.99; wd += 0.0005) {
    double lo = 1.0, hi = 2000.0;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 80; ++it) {
      const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
      if (cost_at(wd, m1) < cost_at(wd, m2)) {
        hi = m2;
      } else {
        lo = m1;
      }
    }
    const double cost = cost_at(wd, 0.5 * (lo + hi));
    if (cost < best) best = cost, best_w = wd;
  }
  CHECK(best_w == Approx(expected).margin(0.001));
}

TEST_CASE("The bit run's footage integral matches quadrature, including its small-a7 series", "[model][rop]") {
  for (double a : {0.0, 1e-6, 0.3, 2.0}) {
    for (double h2 : {0.0, 6.5}) {
      double sum = 0.0;
      const int steps = 200000;
      for (int i = 0; i < steps; ++i) {
        const double h = (i + 0.5) / steps * 0.8;
        sum += std::exp(-a * h) * (1.0 + h2 * h) * 0.8 / steps;
      }
      CHECK(WearFootageIntegral(a, h2, 0.8) == Approx(sum).epsilon(1e-9));
    }
  }
}

}  // namespace
}  // namespace derrick::model
