// The Hammerstein–Wiener front doors of nonlinear_fit.h: the start (identity nonlinearities, an ARX
// linear block, the output's gain and offset), the parameterisation of its gauge, then the
// multi-start (multi_start.h).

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

HammersteinWienerFit RefineHammersteinWiener(HammersteinWienerModel m, const Experiments& u, const Experiments& y,
                                             const NonlinearFitOptions& options) {
  const HammersteinWienerGauge gauge = GaugeFor(m, options.freeze_linear);
  ApplyGauge(gauge, m);
  if (!options.freeze_linear) CheckStable(m.orders, m.oe_params, "the start's linear block");
  Parameterization param;
  // `param` and the residuals point into `m` (its nonlinearities, its structure): it must outlive
  // RunStarts, which is why RunStarts takes it by reference and returns copies.
  param.AddNonlinear(m.input, gauge.unit_input_slope);
  param.AddLinear(m.orders, gauge.unit_linear_gain, options.freeze_linear, m.oe_params);
  param.AddNonlinear(m.output, false);
  FullLayout layout;
  layout.AppendNonlinear(m.input, m.input_params);
  layout.AppendLinear(m.orders, m.oe_params);
  layout.AppendNonlinear(m.output, m.output_params);
  return RunStarts(m, param, layout, u, y, options);
}

}  // namespace

HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerModel& initial, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateHammersteinWienerModel(initial, "nonlinear fit: initial model");
  return RefineHammersteinWiener(initial, u, y, options);
}

HammersteinWienerFit FitHammersteinWiener(const HammersteinWienerSpec& spec, const Experiments& u,
                                          const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateData(u, y, options.init_samples);
  ValidateNonlinearitySpec(spec.input, "nonlinear fit: input nonlinearity");
  ValidateNonlinearitySpec(spec.output, "nonlinear fit: output nonlinearity");
  ValidateOeOrders(spec.orders, "nonlinear fit: linear block");
  if (options.freeze_linear && !spec.initial_linear) {
    throw InputError("nonlinear fit: freeze_linear needs spec.initial_linear");
  }
  const int init = options.init_samples;
  const OeOrders& o = spec.orders;
  const HammersteinWienerGauge gauge = GaugeFor(spec.input.kind, spec.output.kind, options.freeze_linear);

  HammersteinWienerModel m;
  m.orders = o;
  m.sample_time = spec.sample_time;
  NonlinearityStart f = InitialParameters(spec.input, Concatenate(u));
  m.input = f.nonlinearity;
  m.input_params = f.parameters;
  const auto apply_f = [&](const std::vector<double>& ue) {
    std::vector<double> v(ue.size());
    for (size_t t = 0; t < ue.size(); ++t) v[t] = m.input.Evaluate(m.input_params.data(), ue[t]);
    return v;
  };
  const Experiments v = MapEach(u, apply_f);

  m.oe_params = spec.initial_linear ? OeTheta(*spec.initial_linear, o, "initial_linear") : ArxStart(v, y, o, init);
  if (options.freeze_linear) {
    CheckStable(o, m.oe_params, "the frozen linear block");
  } else {
    StabilizeStart(o, m.oe_params);
  }
  if (gauge.unit_linear_gain) {
    const double k = OeStaticGain(o, m.oe_params.data());
    if (!std::isfinite(k) || std::abs(k) < 1e-9) {
      throw InputError("nonlinear fit: the linear start has a zero static gain (the data show no linear "
                       "input-output relation, e.g. an even nonlinearity); give spec.initial_linear");
    }
    for (int j = 0; j < o.nb; ++j) m.oe_params[j] /= k;
  }
  const double linear_gain = OeStaticGain(o, m.oe_params.data());
  const auto apply_linear = [&](const std::vector<double>& ve) { return SimulateLinear(o, m.oe_params, ve); };
  Experiments x = MapEach(v, apply_linear);

  // The output's gain and offset, y ≈ a·x + c, go to the block that can carry them.
  const auto [a, c] = FitAffine(x, y, init);
  const NonlinearitySpec& out = spec.output;
  if (AbsorbsAffine(out.kind)) {
    NonlinearityStart g = InitialParameters(out, Concatenate(x));
    MapOutputAffine(g.nonlinearity, a, c, g.parameters);
    m.output = g.nonlinearity;
    m.output_params = g.parameters;
  } else {
    if (AbsorbsAffine(spec.input.kind)) {
      // x = B/F·(a·f + c') = a·x + c'·B(1)/F(1).
      MapOutputAffine(m.input, a, std::isfinite(linear_gain) && linear_gain != 0.0 ? c / linear_gain : 0.0,
                      m.input_params);
    } else if (!options.freeze_linear) {
      for (int j = 0; j < o.nb; ++j) m.oe_params[j] *= a;  // no offset anywhere: it stays unexplained
    }
    x = MapEach(MapEach(u, apply_f), apply_linear);
    NonlinearityStart g = InitialParameters(out, Concatenate(x));
    m.output = g.nonlinearity;
    m.output_params = g.parameters;
  }
  return RefineHammersteinWiener(m, u, y, options);
}

}  // namespace derrick::identification
