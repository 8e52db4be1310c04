// The output-error fit against systems whose parameters are known: an OE(2,2,1) system at 20 dB
// SNR, and the thesis's identified prototype models (10.5)–(10.6) sampled and re-identified.
//
// Tolerances. Under white output noise of standard deviation σ, the OE estimate is asymptotically
// normal around the truth with covariance σ²(JᵀJ)⁻¹, J the Jacobian of the simulated output with
// respect to θ (the Cramér–Rao bound for Gaussian noise). The tests compute J exactly (Jets through
// the same SimulateOe) and require every error within 4 standard deviations, which a correct
// estimator passes with probability 1 − 6e-5 per quantity; each seed is fixed, so the outcome is
// deterministic and these are also regression tests. Functions of θ (continuous poles, zeros, DC
// gain) get their standard deviations by linear propagation, ∇qᵀΣ∇q, with central differences.
// Each test also states a plain relative tolerance, the number a user would ask for.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

// Ceres's headers bring glog, whose CHECK macro Catch's must replace: include Ceres first.
#include <ceres/jet.h>

#include <Eigen/Dense>

#include "derrick/identification/arx.h"
#include "derrick/identification/continuous_model.h"
#include "derrick/identification/denominator.h"
#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"
#include "derrick/lti/transfer_function.h"

#include "support/test_signals.h"

#include <catch2/catch.hpp>

namespace derrick::identification {
namespace {

using testing::GaussianNoise;
using testing::RandomBinary;

double Rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

std::vector<double> Plus(std::vector<double> a, const std::vector<double>& b) {
  for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
  return a;
}

// σ²(JᵀJ)⁻¹ at θ over the fitted samples, J from Jets through SimulateOe (up to 4 parameters).
Eigen::MatrixXd AsymptoticCovariance(const OeModel& m, const std::vector<double>& u, double sigma) {
  using Jet = ceres::Jet<double, 4>;
  const int p = m.orders.num_parameters();
  REQUIRE(p <= 4);
  const std::vector<double> theta = m.Parameters();
  std::vector<Jet> tj(static_cast<size_t>(p));
  for (int i = 0; i < p; ++i) tj[static_cast<size_t>(i)] = Jet(theta[static_cast<size_t>(i)], i);
  std::vector<Jet> y(u.size());
  SimulateOe<Jet, double>(m.orders, tj.data(), u.data(), static_cast<int>(u.size()), y.data());
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(p, p);
  for (const Jet& yt : y) {
    const Eigen::VectorXd row = yt.v.head(p);
    jtj += row * row.transpose();
  }
  return sigma * sigma * jtj.inverse();
}

// Standard deviation of q(θ) by linear propagation, central differences at a tenth of each
// parameter's own standard deviation (small against the curvature, large against rounding).
double PropagatedSd(const std::function<double(const OeModel&)>& q, const OeModel& m, const Eigen::MatrixXd& cov) {
  const int p = m.orders.num_parameters();
  Eigen::VectorXd grad(p);
  for (int i = 0; i < p; ++i) {
    const double h = 0.1 * std::sqrt(cov(i, i));
    OeModel plus = m, minus = m;
    auto& cp = i < m.orders.nb ? plus.b[static_cast<size_t>(i)] : plus.f[static_cast<size_t>(i - m.orders.nb)];
    auto& cm = i < m.orders.nb ? minus.b[static_cast<size_t>(i)] : minus.f[static_cast<size_t>(i - m.orders.nb)];
    cp += h;
    cm -= h;
    grad(i) = (q(plus) - q(minus)) / (2.0 * h);
  }
  return std::sqrt(grad.dot(cov * grad));
}

OeModel Oe221() {
  OeModel m;
  m.orders = {2, 2, 1};
  m.b = {1.0, 0.5};
  m.f = {-1.5, 0.7};  // poles 0.75 ± 0.37i, |p| = 0.84: a damped resonance
  m.sample_time = 1.0;
  return m;
}

// 2000 samples of white ±1 input and white Gaussian output noise at 20 dB SNR (σ = rms(y)/10).
struct NoisyRecord {
  std::vector<double> u, y_clean, y;
  double sigma;
};

NoisyRecord MakeRecord(const OeModel& truth, int n, int hold, double snr_db, unsigned seed) {
  NoisyRecord r;
  r.u = RandomBinary(n, hold, seed);
  r.y_clean = SimulateModel(truth, r.u);
  r.sigma = Rms(r.y_clean) * std::pow(10.0, -snr_db / 20.0);
  r.y = Plus(r.y_clean, GaussianNoise(r.u.size(), r.sigma, seed + 1000));
  return r;
}

TEST_CASE("OE(2,2,1) at 20 dB SNR: FitOe recovers b and f within 4 standard deviations and 5 %",
          "[identification][oe]") {
  const OeModel truth = Oe221();
  const NoisyRecord data = MakeRecord(truth, 2000, 1, 20.0, 1);
  const OeFitResult fit = FitOe(truth.orders, {{data.u, data.y}}, 1.0);
  INFO(fit.termination);
  CHECK(fit.status == solvers::SolverStatus::kConverged);
  CHECK(fit.optimality <= fit.optimality_tolerance);
  CHECK(fit.stable);
  const Eigen::MatrixXd cov = AsymptoticCovariance(truth, data.u, data.sigma);
  const std::vector<double> estimate = fit.model.Parameters(), exact = truth.Parameters();
  for (size_t i = 0; i < exact.size(); ++i) {
    INFO("theta[" << i << "] = " << estimate[i] << ", true " << exact[i] << ", sd " << std::sqrt(cov(i, i)));
    CHECK(std::abs(estimate[i] - exact[i]) <= 4.0 * std::sqrt(cov(i, i)));
    CHECK(std::abs(estimate[i] - exact[i]) <= 0.05 * std::abs(exact[i]));
  }
  // The residual is the noise: its RMS is σ to within the sampling spread of an RMS (~σ/√(2N)),
  // plus the small misfit of θ̂.
  CHECK(RmsError(data.y, SimulateModel(fit.model, data.u)) == Approx(data.sigma).epsilon(0.05));
  // Against the clean output, what the model explains: 20 dB of noise leaves the fit near 99.5 %.
  CHECK(FitPercent(data.y_clean, SimulateModel(fit.model, data.u)) > 99.0);
}

TEST_CASE("ARX on the same data is biased by the output noise (why OE exists), IV is not", "[identification][arx]") {
  const OeModel truth = Oe221();
  const NoisyRecord data = MakeRecord(truth, 2000, 1, 20.0, 1);
  const Eigen::MatrixXd cov = AsymptoticCovariance(truth, data.u, data.sigma);
  const OeModel arx = FitArx(truth.orders, data.u, data.y, 1.0);
  const OeModel iv = FitInstrumentalVariables(truth.orders, data.u, data.y, 1.0);
  // White noise on y correlates the regressor's past outputs with the equation error, which pulls
  // F's poles toward the origin: f1 = −2·Re p shrinks in magnitude, by far more than noise explains.
  const double sd_f1 = std::sqrt(cov(2, 2));
  INFO("ARX f = " << arx.f[0] << ", " << arx.f[1] << "; IV f = " << iv.f[0] << ", " << iv.f[1]
                  << "; sd(f1) = " << sd_f1);
  CHECK(std::abs(arx.f[0]) < std::abs(truth.f[0]));
  CHECK(std::abs(arx.f[0] - truth.f[0]) > 10.0 * sd_f1);
  CHECK(std::abs(arx.f[0] - truth.f[0]) > 0.05 * std::abs(truth.f[0]));
  CHECK(OePoles(arx.f).cwiseAbs().maxCoeff() < OePoles(truth.f).cwiseAbs().maxCoeff());
  // IV is consistent but, with instruments from the biased ARX model and no prefilter, less
  // efficient than OE (its b2 is 7 % off on this seed where OE's is 1 %): within 10 %, and its f
  // error a fraction of ARX's.
  for (int i = 0; i < 2; ++i) {
    CHECK(std::abs(iv.f[i] - truth.f[i]) <= 0.10 * std::abs(truth.f[i]));
    CHECK(std::abs(iv.b[i] - truth.b[i]) <= 0.10 * std::abs(truth.b[i]));
    CHECK(std::abs(iv.f[i] - truth.f[i]) <= 0.25 * std::abs(arx.f[i] - truth.f[i]));
  }
}

TEST_CASE("Noise-free OE(2,2,1): ARX, IV and OE are exact and the fit is 100 %", "[identification][oe]") {
  const OeModel truth = Oe221();
  const std::vector<double> u = RandomBinary(500, 1, 3);
  const std::vector<double> y = SimulateModel(truth, u);
  for (const OeModel& m : {FitArx(truth.orders, u, y, 1.0), FitInstrumentalVariables(truth.orders, u, y, 1.0),
                           FitOe(truth.orders, {{u, y}}, 1.0).model}) {
    for (size_t i = 0; i < 2; ++i) {
      CHECK(m.b[i] == Approx(truth.b[i]).margin(1e-10));
      CHECK(m.f[i] == Approx(truth.f[i]).margin(1e-10));
    }
    CHECK(FitPercent(y, SimulateModel(m, u)) > 100.0 - 1e-6);
  }
}

TEST_CASE("Several experiments are fitted jointly, and init_samples excludes a transient from the fit",
          "[identification][oe]") {
  const OeModel truth = Oe221();
  // A record cut out of a longer run starts in motion; SimulateOe starts every record at rest.
  const std::vector<double> u_long = RandomBinary(1600, 1, 5);
  const std::vector<double> y_long = SimulateModel(truth, u_long);
  const Experiment moving{std::vector<double>(u_long.begin() + 800, u_long.end()),
                          std::vector<double>(y_long.begin() + 800, y_long.end())};
  const Experiment at_rest{std::vector<double>(u_long.begin(), u_long.begin() + 800),
                           std::vector<double>(y_long.begin(), y_long.begin() + 800)};
  const auto error = [&](const OeModel& m) {
    double e = 0.0;
    for (size_t i = 0; i < 2; ++i) e = std::max({e, std::abs(m.b[i] - truth.b[i]), std::abs(m.f[i] - truth.f[i])});
    return e;
  };
  OeFitOptions plain;
  const double without_window = error(FitOe(truth.orders, {at_rest, moving}, 1.0, plain).model);
  // |p| = 0.84: after 150 samples the transient is 0.84^150 ≈ 5e-12 of its initial size.
  OeFitOptions windowed;
  windowed.init_samples = 150;
  windowed.threads = 2;
  const OeFitResult fit = FitOe(truth.orders, {at_rest, moving}, 1.0, windowed);
  INFO("max parameter error without the window " << without_window << ", with it " << error(fit.model));
  CHECK(error(fit.model) < 1e-8);
  CHECK(without_window > 1e-4);
}

TEST_CASE("A fit forced to start unstable comes back stable, at the truth", "[identification][oe][stability]") {
  const OeModel truth = Oe221();
  const NoisyRecord data = MakeRecord(truth, 2000, 1, 20.0, 1);
  OeFitOptions options;
  OeModel unstable = truth;
  unstable.f = {-(1.25 + 0.6), 1.25 * 0.6};  // real poles 1.25 and 0.6
  unstable.b = {0.3, -0.2};
  REQUIRE_FALSE(IsStableDenominator(unstable.f));
  options.initial_model = unstable;
  options.starts = 1;  // the initial model only: no ARX or IV start to hide behind
  const OeFitResult fit = FitOe(truth.orders, {{data.u, data.y}}, 1.0, options);
  INFO(fit.termination);
  CHECK(fit.start == "initial");
  CHECK(fit.stable);
  CHECK(OePoles(fit.model.f).cwiseAbs().maxCoeff() < 1.0);
  for (size_t i = 0; i < 2; ++i) {
    CHECK(std::abs(fit.model.f[i] - truth.f[i]) <= 0.05 * std::abs(truth.f[i]));
    CHECK(std::abs(fit.model.b[i] - truth.b[i]) <= 0.05 * std::abs(truth.b[i]));
  }
}

TEST_CASE("Data from an unstable plant: the fit stays in the stable set, its pole pinned at the circle",
          "[identification][oe][stability]") {
  // y = u(t−1)/(1 − 1.02 q⁻¹): the simulation-error optimum is unstable. ARX finds it (1.020); the
  // OE fit starts from the reflected estimate and every step across |p| = 1 is rejected, so it ends
  // on the boundary, stable, and says so through `stable` and a pole within 1e-6 of 1.
  OeModel truth;
  truth.orders = {1, 1, 1};
  truth.b = {1.0};
  truth.f = {-1.02};
  truth.sample_time = 1.0;
  const std::vector<double> u = RandomBinary(200, 1, 3);
  const std::vector<double> y = Plus(SimulateModel(truth, u), GaussianNoise(u.size(), 0.5, 4));
  REQUIRE(-FitArx(truth.orders, u, y, 1.0).f[0] > 1.0);
  OeFitOptions options;
  options.starts = 3;
  const OeFitResult fit = FitOe(truth.orders, {{u, y}}, 1.0, options);
  INFO(fit.termination);
  CHECK(fit.stable);
  CHECK(-fit.model.f[0] < 1.0);
  CHECK(-fit.model.f[0] > 1.0 - 1e-6);
}

TEST_CASE("Multi-start keeps the best start and never does worse than one start", "[identification][oe]") {
  const OeModel truth = Oe221();
  const NoisyRecord data = MakeRecord(truth, 1000, 1, 10.0, 9);
  OeFitOptions one, four;
  four.starts = 4;
  four.seed = 42;
  const OeFitResult a = FitOe(truth.orders, {{data.u, data.y}}, 1.0, one);
  const OeFitResult b = FitOe(truth.orders, {{data.u, data.y}}, 1.0, four);
  CHECK(b.final_cost <= a.final_cost * (1.0 + 1e-9));
  CHECK((b.start == "arx" || b.start == "iv" || b.start.rfind("perturbed ", 0) == 0));
  CHECK(b.stable);
  // Same seed, same answer.
  CHECK(FitOe(truth.orders, {{data.u, data.y}}, 1.0, four).model.Parameters() == b.model.Parameters());
}

TEST_CASE("Bad data and options throw InputError", "[identification][oe][errors]") {
  const OeModel truth = Oe221();
  const std::vector<double> u = RandomBinary(100, 1, 1), y = SimulateModel(truth, u);
  CHECK_THROWS_AS(FitOe(truth.orders, {{u, std::vector<double>(99, 0.0)}}, 1.0), InputError);
  CHECK_THROWS_AS(FitOe(truth.orders, {}, 1.0), InputError);
  CHECK_THROWS_AS(FitOe(truth.orders, {{u, y}}, 0.0), InputError);
  CHECK_THROWS_AS(FitOe({0, 2, 1}, {{u, y}}, 1.0), InputError);
  OeFitOptions o;
  o.init_samples = 100;
  CHECK_THROWS_AS(FitOe(truth.orders, {{u, y}}, 1.0, o), InputError);
  o = {};
  o.starts = 0;
  CHECK_THROWS_AS(FitOe(truth.orders, {{u, y}}, 1.0, o), InputError);
  o = {};
  o.initial_model = Oe221();
  o.initial_model->sample_time = 2.0;
  CHECK_THROWS_AS(FitOe(truth.orders, {{u, y}}, 1.0, o), InputError);
  std::vector<double> bad = y;
  bad[7] = NAN;
  CHECK_THROWS_AS(FitArx(truth.orders, u, bad, 1.0), InputError);
  // A constant input does not excite two numerator coefficients.
  const std::vector<double> flat(100, 1.0);
  CHECK_THROWS_AS(FitArx(truth.orders, flat, SimulateModel(truth, flat), 1.0), InputError);
}

// The thesis's identified prototype models (10.5)–(10.6), input motor torque reference, output hook
// speed, are sampled through a ZOH, simulated with a random binary torque at 40 dB SNR, identified
// as OE(2,2,1) and converted back with d2c ZOH.
//
// Sampling. STF1-C1 has poles at −1.32e-4 and −1.45e-3 rad/s (time constants 7560 s and 690 s) and
// a zero at −2.52e-6 rad/s, far below both: at Ts = 0.01 s its discrete poles would sit within 1.3e-6
// of z = 1 and each f would need 12 correct digits. Ts = 10 s puts 69 samples in the fast time
// constant (still 430 samples per radian of the fast pole) and the poles at 0.9987 and 0.9856,
// 0.013 apart. 20 000 samples (2e5 s, 26 slow time constants) with the torque held for 100 samples
// (1000 s, so the input has power from DC to the fast pole) make all three identifiable; the
// zero, which sits below 1/record length, shows only through the DC gain and is the loosest.
// STF1-C2 (poles −2.69e-3 and −3.70e-2 rad/s, non-minimum-phase zero +6.25e-3 rad/s) at Ts = 1 s:
// 27 samples in the fast time constant, 10 000 samples (27 slow time constants), hold 50 s.
struct PrototypeCase {
  const char* name;
  lti::TransferFunction g;
  double ts;
  int samples, hold;
  double pole_tol, zero_tol, dc_tol;  // relative
};

TEST_CASE("(10.5)-(10.6) STF1-C1 and STF1-C2 re-identified from sampled data: poles, zero and DC gain",
          "[identification][oe][thesis]") {
  const PrototypeCase cases[] = {
      {"STF1-C1 (10.5)",
       lti::TransferFunction(lti::Coefficients({2.657e-7, 6.697e-13}), lti::Coefficients({1.0, 1.582e-3, 1.918e-7})),
       10.0, 20000, 100, 0.005, 0.05, 0.05},
      {"STF1-C2 (10.6)",
       lti::TransferFunction(lti::Coefficients({-2.935e-6, 1.834e-8}), lti::Coefficients({1.0, 3.974e-2, 9.968e-5})),
       1.0, 10000, 50, 0.005, 0.01, 0.01},
  };
  for (const PrototypeCase& c : cases) {
    INFO(c.name);
    const OeModel truth = ToDiscrete(c.g, c.ts, Method::kZoh, 1);
    const NoisyRecord data = MakeRecord(truth, c.samples, c.hold, 40.0, 7);
    const OeFitResult fit = FitOe(truth.orders, {{data.u, data.y}}, c.ts);
    INFO(fit.termination);
    REQUIRE(fit.stable);
    const lti::TransferFunction g = ToContinuous(fit.model, Method::kZoh);
    REQUIRE(g.order() == 2);
    REQUIRE(g.numerator().size() == 2);
    CHECK(ContinuousDeadTime(fit.model, Method::kZoh) == 0.0);
    const Eigen::MatrixXd cov = AsymptoticCovariance(truth, data.u, data.sigma);
    // Real poles, sorted; the slow one first.
    const auto pole = [](const lti::TransferFunction& h, int k) {
      Eigen::VectorXd p = h.Poles().real();
      std::sort(p.data(), p.data() + p.size(), [](double a, double b) { return std::abs(a) < std::abs(b); });
      return p(k);
    };
    const auto zero = [](const lti::TransferFunction& h) { return h.Zeros()(0).real(); };
    const std::function<double(const OeModel&)> quantities[] = {
        [&](const OeModel& m) { return pole(ToContinuous(m, Method::kZoh), 0); },
        [&](const OeModel& m) { return pole(ToContinuous(m, Method::kZoh), 1); },
        [&](const OeModel& m) { return zero(ToContinuous(m, Method::kZoh)); },
        [&](const OeModel& m) { return ToContinuous(m, Method::kZoh).DcGain(); },
    };
    const char* names[] = {"slow pole", "fast pole", "zero", "DC gain"};
    const double tolerances[] = {c.pole_tol, c.pole_tol, c.zero_tol, c.dc_tol};
    const double expected[] = {pole(c.g, 0), pole(c.g, 1), zero(c.g), c.g.DcGain()};
    for (int q = 0; q < 4; ++q) {
      const double value = quantities[q](fit.model);
      const double sd = PropagatedSd(quantities[q], truth, cov);
      INFO(names[q] << ": " << value << ", thesis " << expected[q] << ", relative error "
                    << std::abs(value / expected[q] - 1.0) << ", sd " << sd);
      CHECK(std::abs(value - expected[q]) <= 4.0 * sd);
      CHECK(std::abs(value / expected[q] - 1.0) <= tolerances[q]);
    }
    CHECK(FitPercent(data.y_clean, SimulateModel(fit.model, data.u)) > 99.5);
  }
}

}  // namespace
}  // namespace derrick::identification
