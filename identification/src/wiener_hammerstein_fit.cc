// The Wiener–Hammerstein front doors of nonlinear_fit.h: the start (the whole linear behaviour in the
// first block, a pure delay in the second, an identity nonlinearity between), the parameterisation of
// its gauge, then the multi-start (multi_start.h).

#include <cmath>
#include <string>
#include <vector>

#include "derrick/identification/nonlinear_fit.h"
#include "derrick/input_error.h"
#include "multi_start.h"
#include "nonlinear_fit_inputs.h"
#include "nonlinear_fit_start.h"

namespace derrick::identification {

using internal::ArxStart;
using internal::CheckStable;
using internal::Concatenate;
using internal::Experiments;
using internal::FitAffine;
using internal::FullLayout;
using internal::MapEach;
using internal::OeTheta;
using internal::Parameterization;
using internal::RunStarts;
using internal::SimulateLinear;
using internal::StabilizeStart;
using internal::ValidateData;

namespace {

WienerHammersteinFit RefineWienerHammerstein(WienerHammersteinModel m, const Experiments& u, const Experiments& y,
                                             const NonlinearFitOptions& options) {
  const WienerHammersteinGauge gauge = GaugeFor(m, options.freeze_linear);
  ApplyGauge(gauge, m);
  if (!options.freeze_linear) {
    CheckStable(m.first_orders, m.first_params, "the start's first linear block");
    CheckStable(m.second_orders, m.second_params, "the start's second linear block");
  }
  Parameterization param;
  param.AddLinear(m.first_orders, gauge.unit_first_gain, options.freeze_linear, m.first_params);
  param.AddNonlinear(m.nonlinearity, false);
  param.AddLinear(m.second_orders, gauge.unit_second_gain, options.freeze_linear, m.second_params);
  FullLayout layout;
  layout.AppendLinear(m.first_orders, m.first_params);
  layout.AppendNonlinear(m.nonlinearity, m.nonlinearity_params);
  layout.AppendLinear(m.second_orders, m.second_params);
  return RunStarts(m, param, layout, u, y, options);
}

}  // namespace

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinModel& initial, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateWienerHammersteinModel(initial, "nonlinear fit: initial model");
  return RefineWienerHammerstein(initial, u, y, options);
}

WienerHammersteinFit FitWienerHammerstein(const WienerHammersteinSpec& spec, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateOeOrders(spec.first_orders, "nonlinear fit: first linear block");
  ValidateOeOrders(spec.second_orders, "nonlinear fit: second linear block");
  ValidateNonlinearitySpec(spec.nonlinearity, "nonlinear fit: nonlinearity");
  if (spec.initial_first.has_value() != spec.initial_second.has_value()) {
    throw InputError("nonlinear fit: give both initial linear blocks of a Wiener-Hammerstein model, or neither");
  }
  if (options.freeze_linear && !spec.initial_first) {
    throw InputError("nonlinear fit: freeze_linear needs spec.initial_first and spec.initial_second");
  }
  const int init = options.init_samples;
  const OeOrders &o1 = spec.first_orders, &o2 = spec.second_orders;
  const WienerHammersteinGauge gauge = GaugeFor(spec.nonlinearity.kind, options.freeze_linear);

  WienerHammersteinModel m;
  m.first_orders = o1;
  m.second_orders = o2;
  m.sample_time = spec.sample_time;
  if (spec.initial_first) {
    m.first_params = OeTheta(*spec.initial_first, o1, "initial_first");
    m.second_params = OeTheta(*spec.initial_second, o2, "initial_second");
  } else {
    // The whole linear behaviour, with both delays, in the first block; the second a pure delay.
    OeOrders arx = o1;
    arx.nk = o1.nk + o2.nk;
    if (arx.nk > 50) {
      // Each block's delay is valid alone; their sum, which the start fits as one ARX delay, is
      // not (the message was "ARX fit: nk must be 0..50, got 51" for nk2 = 50).
      throw InputError("nonlinear fit: the blocks' delays nk1 + nk2 = " + std::to_string(o1.nk) + " + " +
                       std::to_string(o2.nk) + " = " + std::to_string(arx.nk) +
                       " samples exceed 50, which the ARX start fits as one delay; give smaller delays or both "
                       "initial linear blocks");
    }
    m.first_params = ArxStart(u, y, arx, init);
    m.second_params.assign(o2.num_parameters(), 0.0);
    m.second_params[0] = 1.0;
  }
  if (options.freeze_linear) {
    CheckStable(o1, m.first_params, "the frozen first linear block");
    CheckStable(o2, m.second_params, "the frozen second linear block");
  } else {
    StabilizeStart(o1, m.first_params);
    StabilizeStart(o2, m.second_params);
  }
  // Without an input map on h (unit gain, and saturation and dead zone by homogeneity), the first
  // block's gain goes to the second.
  const bool through = !AbsorbsAffine(spec.nonlinearity.kind);
  if (gauge.unit_first_gain) {
    const double k = OeStaticGain(o1, m.first_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the first linear block's start has a zero static gain; give initial blocks");
    }
    for (int j = 0; j < o1.nb; ++j) m.first_params[j] /= k;
    if (through) {
      for (int j = 0; j < o2.nb; ++j) m.second_params[j] *= k;
    }
  }
  if (gauge.unit_second_gain) {
    const double k = OeStaticGain(o2, m.second_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the second linear block's start has a zero static gain; give initial blocks");
    }
    for (int j = 0; j < o2.nb; ++j) m.second_params[j] /= k;
  }
  const Experiments x1 = MapEach(u, [&](const std::vector<double>& ue) { return SimulateLinear(o1, m.first_params, ue); });
  NonlinearityStart h = InitialParameters(spec.nonlinearity, Concatenate(x1));
  m.nonlinearity = h.nonlinearity;
  m.nonlinearity_params = h.parameters;
  const Experiments w = MapEach(x1, [&](const std::vector<double>& xe) {
    std::vector<double> v(xe.size());
    for (size_t t = 0; t < xe.size(); ++t) v[t] = m.nonlinearity.Evaluate(m.nonlinearity_params.data(), xe[t]);
    return SimulateLinear(o2, m.second_params, v);
  });
  const auto [a, c] = FitAffine(w, y, init);
  const double k2 = OeStaticGain(o2, m.second_params.data());
  if (AbsorbsAffine(spec.nonlinearity.kind)) {
    MapOutputAffine(m.nonlinearity, a, std::isfinite(k2) && k2 != 0.0 ? c / k2 : 0.0, m.nonlinearity_params);
  } else if (!options.freeze_linear) {
    for (int j = 0; j < o2.nb; ++j) m.second_params[j] *= a;  // no offset anywhere: it stays unexplained
  }
  return RefineWienerHammerstein(m, u, y, options);
}

}  // namespace derrick::identification
