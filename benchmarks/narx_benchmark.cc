// NARX identification (issue 17): a Duffing oscillator (a cubic spring inside its own feedback
// loop, identification/duffing_oscillator.h) identified from a noisy multisine record and checked
// in free run on a second record with other phases, by polynomial NARX (FROLS and simulation-error
// selection, each refined on the simulation error) and a polynomial nonlinear state-space model
// (PNLSS) against the block-oriented models and the best linear model. It prints and writes JSON and asserts nothing (DESIGN.md §7).
//
//   build/release/benchmarks/narx_benchmark [samples = 100000] [threads = 2] [out.json]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/duffing_oscillator.h"
#include "derrick/identification/narx_fit.h"
#include "derrick/identification/nonlinear_fit.h"
#include "derrick/identification/nonlinear_state_space_fit.h"
#include "derrick/identification/oe_fit.h"
#include "derrick/identification/validation.h"

namespace id = derrick::identification;

namespace {

double Rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / x.size());
}

// The free-run error on the validation record, in % of the noise-free output's RMS.
double ErrorPercent(const std::vector<double>& y_hat, const std::vector<double>& y_clean) {
  double s = 0.0;
  for (size_t t = 0; t < y_hat.size(); ++t) s += (y_hat[t] - y_clean[t]) * (y_hat[t] - y_clean[t]);
  return 100.0 * std::sqrt(s / y_hat.size()) / Rms(y_clean);
}

}  // namespace

int main(int argc, char** argv) {
  const int samples = argc > 1 ? std::atoi(argv[1]) : 100000;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const std::string out = argc > 3 ? argv[3] : "narx_benchmark.json";
  id::DuffingSpec spec;
  spec.samples = samples;
  spec.noise = 0.01;
  spec.seed = 1;
  const id::DuffingRecord est = id::SimulateDuffing(spec);
  spec.seed = 2;
  const id::DuffingRecord val = id::SimulateDuffing(spec);
  std::printf("Duffing oscillator m x'' + c x' + k x + k3 x^3 = u: %d samples at %.3g s, output RMS %.3g m, noise %.3g m, %d threads\n",
              samples, spec.sample_time, Rms(est.y_clean), spec.noise, threads);
  std::printf("%-44s %10s %14s %12s\n", "model", "fit [s]", "val. error [%]", "parameters");

  id::NonlinearFitOptions o;
  o.threads = threads;
  o.starts = 2;
  o.max_iterations = 100;
  nlohmann::json rows = nlohmann::json::array();
  auto report = [&](const std::string& name, double seconds, const std::vector<double>& y_hat, int parameters,
                    const std::string& status) {
    const double e = ErrorPercent(y_hat, val.y_clean);
    std::printf("%-44s %10.3f %14.4g %12d  %s\n", name.c_str(), seconds, e, parameters, status.c_str());
    rows.push_back({{"model", name},
                    {"fit_wall_s", seconds},
                    {"validation_error_percent_of_output_rms", e},
                    {"parameters", parameters},
                    {"status", status}});
  };
  auto timed = [](const std::function<void()>& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  for (auto [label, method] : {std::pair{"NARX ny=2 nu=2 degree 3, FROLS + free run", id::TermSelectionMethod::kFrols},
                               std::pair{"NARX ny=2 nu=2 degree 3, SEMP + free run", id::TermSelectionMethod::kSimulationError}}) {
    id::NarxSpec ns;
    ns.orders = {2, 2, 1};
    ns.degree = 3;
    ns.max_terms = 20;
    ns.selection = method;
    ns.sample_time = spec.sample_time;
    id::NarxFit fit;
    const double s = timed([&] { fit = id::FitNarx(ns, {est.u}, {est.y}, o); });
    report(std::string(label) + " (" + std::to_string(fit.model.terms.size()) + " terms)", s, id::Simulate(fit.model, val.u),
           id::NumParameters(fit.model), id::ToString(fit.status));
  }
  for (int degree : {1, 3}) {
    id::NonlinearStateSpaceSpec ss;
    ss.states = 2;
    ss.state_degree = degree;
    ss.output_degree = degree;
    ss.sample_time = spec.sample_time;
    id::NonlinearStateSpaceFit fit;
    id::MimoRecord rec{{est.u}, {est.y}}, vrec{{val.u}, {val.y}};
    const double s = timed([&] { fit = id::FitNonlinearStateSpace(ss, {rec}, o); });
    const auto y = id::Simulate(fit.model, vrec);
    report(degree == 1 ? "state space, 2 states, linear" : "PNLSS 2 states, degree 3 (state and output)", s,
           y[0].empty() ? std::vector<double>(val.u.size(), NAN) : y[0], fit.model.num_parameters(), id::ToString(fit.status));
  }
  {
    id::OeFitOptions oo;
    oo.threads = threads;
    id::OeFitResult fit;
    const double s = timed([&] { fit = id::FitOe({2, 2, 1}, {{est.u, est.y}}, spec.sample_time, oo); });
    report("OE(2,2,1) (best linear)", s, id::SimulateModel(fit.model, val.u), 4, id::ToString(fit.status));
  }
  struct Hw {
    const char* name;
    const char* input;
    const char* output;
  };
  for (const Hw& h : {Hw{"HW pwlinear(10) + OE(2,2,1) + pwlinear(10)", "pwlinear(10)", "pwlinear(10)"},
                      Hw{"HW unitgain + OE(3,3,1) + pwlinear(10)", "unitgain", "pwlinear(10)"},
                      Hw{"HW poly(3) + OE(2,2,1) + poly(3)", "poly(3)", "poly(3)"}}) {
    id::HammersteinWienerSpec hs;
    hs.input = id::ParseNonlinearity(h.input);
    hs.output = id::ParseNonlinearity(h.output);
    hs.orders = std::string(h.input) == "unitgain" ? id::OeOrders{3, 3, 1} : id::OeOrders{2, 2, 1};
    hs.sample_time = spec.sample_time;
    id::HammersteinWienerFit fit;
    const double s = timed([&] { fit = id::FitHammersteinWiener(hs, {est.u}, {est.y}, o); });
    report(h.name, s, id::Simulate(fit.model, val.u), id::NumParameters(fit.model), id::ToString(fit.status));
  }
  {
    id::WienerHammersteinSpec ws;
    ws.first_orders = {2, 2, 1};
    ws.nonlinearity = id::ParseNonlinearity("pwlinear(10)");
    ws.second_orders = {2, 2, 0};
    ws.sample_time = spec.sample_time;
    id::WienerHammersteinFit fit;
    const double s = timed([&] { fit = id::FitWienerHammerstein(ws, {est.u}, {est.y}, o); });
    report("WH OE(2,2,1) + pwlinear(10) + OE(2,2,0)", s, id::Simulate(fit.model, val.u), id::NumParameters(fit.model),
           id::ToString(fit.status));
  }
  std::ofstream(out) << nlohmann::json{{"system", "Duffing oscillator (identification/duffing_oscillator.h)"},
                                       {"samples", samples},
                                       {"sample_time_s", spec.sample_time},
                                       {"noise_m", spec.noise},
                                       {"threads", threads},
                                       {"fits", rows}}
                                .dump(2)
                     << "\n";
  std::printf("-> %s\n", out.c_str());
}
