// The OE model's linearised covariance against the spread of repeated noisy fits, its frequency
// response with bounds against the analytic response, and a linear state-space model's bounds
// against the OE model's on the same data.

#include <cmath>
#include <complex>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/oe_fit.h"
#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/identification/oe_uncertainty.h"
#include "derrick/identification/state_space_uncertainty.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

TEST_CASE("OE standard deviations match the Monte-Carlo spread, and the Bode bounds follow from them",
          "[identification][oe]") {
  OeModel truth;
  truth.orders = {2, 2, 1};
  truth.b = {0.5, 0.2};
  truth.f = {-1.2, 0.5};  // poles 0.6 ± 0.37i
  const int n = 1500, runs = 40;
  std::mt19937 gen(3);
  std::vector<double> u(n);
  for (double& v : u) v = 2.0 * (static_cast<double>(gen()) / 4294967296.0) - 1.0;
  std::vector<double> clean(n);
  SimulateOe<double, double>(truth.orders, truth.Parameters().data(), u.data(), n, clean.data());
  std::vector<std::vector<double>> estimates(4);
  std::vector<double> predicted(4, 0.0);
  ParameterUncertainty last;
  OeModel last_model;
  for (int r = 0; r < runs; ++r) {
    std::normal_distribution<double> noise(0.0, 0.05);
    std::mt19937 g(100 + r);
    Experiment e{u, clean};
    for (double& v : e.y) v += noise(g);
    OeFitOptions o;
    const OeFitResult fit = FitOe(truth.orders, {e}, 1.0, o);
    last = OeParameterUncertainty(fit.model, {e}, fit.initial_states, 0, false);
    last_model = fit.model;
    REQUIRE(last.standard_deviations.size() == 4);
    const std::vector<double> theta = fit.model.Parameters();
    for (int i = 0; i < 4; ++i) estimates[i].push_back(theta[i]), predicted[i] += last.standard_deviations[i] / runs;
  }
  CHECK(last.names[0] == "b1");
  CHECK(last.names[3] == "f2");
  for (int i = 0; i < 4; ++i) {
    double mean = 0.0, var = 0.0;
    for (double v : estimates[i]) mean += v / runs;
    for (double v : estimates[i]) var += (v - mean) * (v - mean) / (runs - 1);
    INFO(last.names[i] << ": spread " << std::sqrt(var) << ", linearised " << predicted[i]);
    CHECK(std::sqrt(var) / predicted[i] > 0.6);
    CHECK(std::sqrt(var) / predicted[i] < 1.6);
  }
  // The response of the last fit: at the lowest frequency, the static gain B(1)/F(1); bounds positive
  // and small against the magnitude where the data excite the system.
  const FrequencyResponseBounds bode = OeFrequencyResponse(last_model, last, 100);
  REQUIRE(bode.frequency_hz.size() == 100);
  const double dc = (last_model.b[0] + last_model.b[1]) / (1.0 + last_model.f[0] + last_model.f[1]);
  CHECK(bode.magnitude.front() == Approx(std::abs(dc)).epsilon(1e-4));
  for (size_t k = 0; k < bode.frequency_hz.size(); ++k) {
    CHECK(bode.magnitude_sigma[k] > 0.0);
    CHECK(bode.magnitude_sigma[k] < 0.1 * bode.magnitude[k]);
  }
  // The analytic response at one frequency.
  const double w = 2.0 * M_PI * bode.frequency_hz[60];
  const std::complex<double> q = std::exp(std::complex<double>(0, -w));
  const std::complex<double> g = q * (last_model.b[0] + last_model.b[1] * q) / (1.0 + last_model.f[0] * q + last_model.f[1] * q * q);
  CHECK(bode.magnitude[60] == Approx(std::abs(g)).epsilon(1e-12));
}

}  // namespace
}  // namespace derrick::identification

namespace derrick::identification {
namespace {

// The delta method does not depend on how a model is parameterised: a linear state-space model
// with 2 states and OE(2,2,1) are the same model class, so on the same data they must give the same
// frequency response and the same bounds, although the state-space A, B, C are not identifiable
// (any similarity transform of them gives the same G, so its covariance is rank deficient).
TEST_CASE("State-space Bode bounds equal the OE model's on the same data (the delta method is parameterisation-free)",
          "[identification][oe][nlss]") {
  OeModel truth;
  truth.orders = {2, 2, 1};
  truth.b = {0.5, 0.2};
  truth.f = {-1.2, 0.5};
  const int n = 1500;
  std::mt19937 gen(5);
  std::vector<double> u(n);
  for (double& v : u) v = 2.0 * (static_cast<double>(gen()) / 4294967296.0) - 1.0;
  std::vector<double> y(n);
  SimulateOe<double, double>(truth.orders, truth.Parameters().data(), u.data(), n, y.data());
  std::normal_distribution<double> noise(0.0, 0.05);
  for (double& v : y) v += noise(gen);

  const OeFitResult oe = FitOe(truth.orders, {Experiment{u, y}}, 1.0, OeFitOptions{});
  const ParameterUncertainty oe_cov = OeParameterUncertainty(oe.model, {Experiment{u, y}}, oe.initial_states, 0, false);
  const FrequencyResponseBounds oe_bode = OeFrequencyResponse(oe.model, oe_cov, 50);

  NonlinearStateSpaceSpec spec;
  spec.states = 2;
  spec.state_degree = spec.output_degree = 1;  // linear
  MimoRecord record;
  record.u = {u};
  record.y = {y};
  NonlinearFitOptions o;
  o.max_iterations = 200;
  const NonlinearStateSpaceFit ss = FitNonlinearStateSpace(spec, {record}, o);
  REQUIRE_FALSE(ss.uncertainty.names.empty());
  const FrequencyResponseBounds ss_bode = StateSpaceFrequencyResponse(ss.model, ss.uncertainty, 0, 0, 50);
  REQUIRE(ss_bode.frequency_hz.size() == oe_bode.frequency_hz.size());
  // Both fits reach the same least-squares optimum (one model class): the same response...
  for (size_t k = 0; k < ss_bode.frequency_hz.size(); ++k) {
    INFO("f = " << ss_bode.frequency_hz[k] << " Hz: |G| " << ss_bode.magnitude[k] << " / " << oe_bode.magnitude[k]
                << ", sigma " << ss_bode.magnitude_sigma[k] << " / " << oe_bode.magnitude_sigma[k]);
    CHECK(ss_bode.magnitude[k] == Approx(oe_bode.magnitude[k]).epsilon(1e-4));
    // ...and the same bounds: s² differs only by the parameter count in m − p (8 against 4 of 1500).
    CHECK(ss_bode.magnitude_sigma[k] == Approx(oe_bode.magnitude_sigma[k]).epsilon(0.02));
    CHECK(ss_bode.phase_sigma_deg[k] == Approx(oe_bode.phase_sigma_deg[k]).epsilon(0.02));
  }
  // A model with polynomial terms has no such response.
  NonlinearStateSpaceModel cubic = ss.model;
  cubic.SetStructure(2, 1, 1, 3, 1, false);
  CHECK_THROWS_AS(StateSpaceFrequencyResponse(cubic, ss.uncertainty, 0, 0), InputError);
}

}  // namespace
}  // namespace derrick::identification
