#include "derrick/identification/rop_fit.h"

#include <algorithm>
#include <cmath>
#include <memory>


#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"
#include "derrick/units/units.h"

namespace derrick::identification {
namespace {

constexpr int kMaxCoefficients = 8;

// ln ROP (ROP in ft/h) of the model at one sample, for double and Jet.
template <typename T>
T LogRop(RopModelKind kind, const T* c, const RopSample& s, double bit_diameter, const model::BourgoyneYoungNormals& n) {
  using std::exp;
  using std::log;
  const double d_in = bit_diameter / units::kInch;
  const double w_klb = s.wob / units::kKiloPoundForce, rpm = s.rotary_speed / units::kRpm;
  switch (kind) {
    case RopModelKind::kBourgoyneYoung: {
      // The same factors as model::BourgoyneYoungRop, in logs; a missing input leaves its factor 1.
      const double tvd = s.depth / units::kFoot, ppg = 119.826427316897;
      T v = T(2.303) * (c[0] + c[1] * (n.normal_depth_ft - tvd));
      if (std::isfinite(s.pore_gradient)) {
        const double epp = s.pore_gradient / ppg;
        v += T(2.303) * c[2] * std::pow(tvd, 0.69) * (epp - n.normal_pore_gradient_ppg);
        if (std::isfinite(s.ecd)) v += T(2.303) * c[3] * tvd * (epp - s.ecd / ppg);
      }
      v += c[4] * std::log((w_klb / d_in - n.threshold_klb_in) / (n.wob_per_diameter_klb_in - n.threshold_klb_in));
      v += c[5] * std::log(rpm / n.rotary_speed_rpm);
      if (std::isfinite(s.tooth_wear)) v -= c[6] * s.tooth_wear;
      if (std::isfinite(s.jet_force)) v += c[7] * std::log(s.jet_force / units::kPoundForce / n.jet_force_lbf);
      return v;
    }
    case RopModelKind::kBingham: return c[0] + c[1] * std::log(w_klb / d_in) + T(std::log(rpm));
    case RopModelKind::kWarren: {
      const T a = exp(c[0]), b = c[1], cc = exp(c[2]);
      return -log(a * (d_in * d_in * d_in) / (exp(b * std::log(rpm)) * (w_klb * w_klb)) + cc / (rpm * d_in));
    }
  }
  return T(0.0);
}

// r_i = √w_i·(ln ROP_i − ln ROP_model) over the estimated coefficients; w_i are the robust loss's
// weights of the current reweighting (shared with the loop that updates them).
struct WeightedLogResidual {
  RopModelKind kind;
  const std::vector<RopSample>* samples;
  double bit_diameter;
  model::BourgoyneYoungNormals normals;
  std::vector<double> held;  ///< every coefficient; the free ones are overwritten per evaluation
  std::vector<int> free;
  std::shared_ptr<std::vector<double>> weights;

  template <typename T>
  bool operator()(const T* p, T* r) const {
    T c[kMaxCoefficients];
    for (size_t i = 0; i < held.size(); ++i) c[i] = T(held[i]);
    for (size_t k = 0; k < free.size(); ++k) c[free[k]] = p[k];
    for (size_t i = 0; i < samples->size(); ++i) {
      const RopSample& s = (*samples)[i];
      r[i] = std::sqrt((*weights)[i]) *
             (T(std::log(s.rop / units::kFeetPerHour)) - LogRop(kind, c, s, bit_diameter, normals));
    }
    return true;
  }
  std::vector<double> Full(const double* p) const {
    std::vector<double> c = held;
    for (size_t k = 0; k < free.size(); ++k) c[free[k]] = p[k];
    return c;
  }
  double Unweighted(const double* c, const RopSample& s) const {
    return std::log(s.rop / units::kFeetPerHour) - LogRop(kind, c, s, bit_diameter, normals);
  }
};

void CheckSample(const RopSample& s, size_t i, double bit_diameter, const model::BourgoyneYoungNormals& n) {
  const std::string at = "ROP fit, sample " + std::to_string(i);
  if (!(s.rop > 0.0) || !(s.wob > 0.0) || !(s.rotary_speed > 0.0) || !std::isfinite(s.depth) || !std::isfinite(s.rop) ||
      !std::isfinite(s.wob) || !std::isfinite(s.rotary_speed)) {
    throw InputError(at + ": ROP, WOB and rotary speed must be positive and finite, and the depth finite (filter "
                          "off-bottom rows first)");
  }
  if (!(s.wob / units::kKiloPoundForce / (bit_diameter / units::kInch) > n.threshold_klb_in)) {
    throw InputError(at + ": WOB per bit diameter at or below the threshold (W/d)t");
  }
}

}  // namespace

std::string ToString(RopModelKind k) {
  switch (k) {
    case RopModelKind::kBourgoyneYoung: return "bourgoyne_young";
    case RopModelKind::kBingham: return "bingham";
    case RopModelKind::kWarren: return "warren";
  }
  return "bourgoyne_young";
}

RopModelKind ParseRopModelKind(const std::string& name) {
  for (RopModelKind k : {RopModelKind::kBourgoyneYoung, RopModelKind::kBingham, RopModelKind::kWarren}) {
    if (name == ToString(k)) return k;
  }
  throw InputError("ROP model '" + name + "': expected \"bourgoyne_young\", \"bingham\" or \"warren\"");
}

RopCoefficientBounds DefaultBounds(RopModelKind kind) {
  switch (kind) {
    case RopModelKind::kBourgoyneYoung:
      return {{"a1", "a2", "a3", "a4", "a5", "a6", "a7", "a8"},
              {0.5, 1e-6, 1e-6, 1e-6, 0.5, 0.4, 0.3, 0.3},
              {1.9, 5e-4, 9e-4, 1e-4, 2.0, 1.0, 1.5, 0.6},
              {1.2, 1e-4, 1e-4, 1e-5, 1.0, 0.6, 0.5, 0.4}};
    case RopModelKind::kBingham: return {{"ln_K", "a5"}, {-20.0, 0.1}, {20.0, 3.0}, {-2.0, 1.0}};
    case RopModelKind::kWarren: return {{"ln_a", "b", "ln_c"}, {-30.0, 0.1, -30.0}, {30.0, 2.0, 30.0}, {-5.0, 0.8, 0.0}};
  }
  return {};
}

RopFitResult FitRopModel(RopModelKind kind, const std::vector<RopSample>& samples, const RopFitOptions& o) {
  RopCoefficientBounds b = DefaultBounds(kind);
  const size_t nc = b.names.size();
  if (!o.lower.empty() || !o.upper.empty()) {
    if (o.lower.size() != nc || o.upper.size() != nc) {
      throw InputError("ROP fit: " + std::to_string(nc) + " lower and upper bounds expected for " + ToString(kind));
    }
    b.lower = o.lower;
    b.upper = o.upper;
  }
  for (size_t i = 0; i < nc; ++i) {
    if (!(b.lower[i] < b.upper[i])) throw InputError("ROP fit: bound of " + b.names[i] + " has lower >= upper");
    b.initial[i] = std::clamp(b.initial[i], b.lower[i], b.upper[i]);
  }
  if (!(o.bit_diameter > 0.0) || !(o.loss_scale > 0.0) || o.max_iterations < 1) {
    throw InputError("ROP fit: bit diameter and loss scale must be positive, max_iterations >= 1");
  }
  if (o.loss != "huber" && o.loss != "cauchy" && o.loss != "none") {
    throw InputError("ROP fit: loss '" + o.loss + "', expected \"huber\", \"cauchy\" or \"none\"");
  }
  for (size_t i = 0; i < samples.size(); ++i) CheckSample(samples[i], i, o.bit_diameter, o.normals);

  RopFitResult out;
  RopModel& m = out.model;
  m.kind = kind;
  m.names = b.names;
  m.coefficients = b.initial;
  m.estimated.assign(nc, true);
  m.bit_diameter = o.bit_diameter;
  m.normals = o.normals;
  if (kind == RopModelKind::kBourgoyneYoung) {
    // Hold the coefficients whose inputs are missing (or constant: no information either).
    const auto all = [&](auto pred) { return std::all_of(samples.begin(), samples.end(), pred); };
    const auto hold = [&](int k, const std::string& why) {
      m.estimated[k] = false;
      m.coefficients[k] = 0.0;
      out.reduction += (out.reduction.empty() ? "" : "; ") + m.names[k] + " held at 0 (" + why + ")";
    };
    const double d0 = samples.empty() ? 0.0 : samples.front().depth;
    if (all([&](const RopSample& s) { return std::abs(s.depth - d0) < 1e-9; })) hold(1, "depth constant");
    if (all([](const RopSample& s) { return !std::isfinite(s.pore_gradient); })) hold(2, "no pore-pressure gradient");
    if (all([](const RopSample& s) { return !std::isfinite(s.pore_gradient) || !std::isfinite(s.ecd); })) {
      hold(3, "no pore-pressure gradient and ECD");
    }
    if (all([](const RopSample& s) { return !std::isfinite(s.tooth_wear); })) hold(6, "no tooth wear");
    if (all([](const RopSample& s) { return !std::isfinite(s.jet_force); })) hold(7, "no jet impact force");
  }
  const int free = static_cast<int>(std::count(m.estimated.begin(), m.estimated.end(), true));
  if (static_cast<int>(samples.size()) < free + 1) {
    throw InputError("ROP fit: " + std::to_string(samples.size()) + " samples for " + std::to_string(free) +
                     " coefficients of " + ToString(kind));
  }

  // Only the estimated coefficients are variables; the held ones stay at their value in `held`.
  auto weights = std::make_shared<std::vector<double>>(samples.size(), 1.0);
  WeightedLogResidual residual{kind, &samples, o.bit_diameter, o.normals, m.coefficients, {}, weights};
  std::vector<solvers::BoundedParameter> parameters;
  for (size_t i = 0; i < nc; ++i) {
    if (!m.estimated[i]) continue;
    residual.free.push_back(static_cast<int>(i));
    // Scale = the box's width: the optimality measure reads "relative change of the cost for a step
    // across the whole literature range", the same for a1 (~1) and a2 (~1e-4).
    parameters.push_back({m.names[i], m.coefficients[i], b.lower[i], b.upper[i], b.upper[i] - b.lower[i]});
  }
  const solvers::ResidualModelOf<WeightedLogResidual> model(residual, static_cast<int>(residual.free.size()),
                                                           static_cast<int>(samples.size()));
  const WeightedLogResidual& f = model.functor();
  // A robust loss by iteratively reweighted least squares: ρ is concave in s = r², so the weighted
  // problem with w_i = ρ'(r_i²) at the current point majorises Σρ and each solve lowers it (an MM
  // iteration); at a fixed point the weighted gradient is the robust gradient, so the engine's
  // optimality measure at the start of a solve is the robust problem's (relative to the weighted
  // cost rather than to ½Σρ, the same up to that constant). The loop ends when a solve
  // finds nothing to do there.
  solvers::LeastSquaresOptions lo;
  lo.max_iterations = o.max_iterations;
  lo.method = o.method;
  lo.optimality_tolerance = o.optimality_tolerance;
  const auto loss_weight = [&](double res) {
    const double s2 = res * res, a = o.loss_scale;
    if (o.loss == "huber") return s2 <= a * a ? 1.0 : a / std::sqrt(s2);
    if (o.loss == "cauchy") return 1.0 / (1.0 + s2 / (a * a));
    return 1.0;
  };
  const auto robust_cost = [&](const std::vector<double>& full) {
    double sum = 0.0;
    for (const RopSample& x : samples) {
      const double res = f.Unweighted(full.data(), x), s2 = res * res, a = o.loss_scale;
      sum += o.loss == "huber"    ? (s2 <= a * a ? s2 : 2.0 * a * std::sqrt(s2) - a * a)
             : o.loss == "cauchy" ? a * a * std::log1p(s2 / (a * a))
                                  : s2;
    }
    return 0.5 * sum;  // Ceres's convention, ½Σρ(r²), as this result has always reported
  };
  constexpr int kMaxReweightings = 100;
  constexpr double kWeightsUnchanged = 1e-14;  // weights are in (0, 1]: a few ulps
  solvers::LeastSquaresResult solve;
  int iterations = 0, reweightings = 0;
  for (;;) {
    solvers::LeastSquaresProblem problem;
    problem.parameter_sets.push_back({"coefficients", parameters});
    problem.blocks.push_back({"log ROP", &model, 0, 1.0});
    solve = solvers::SolveLeastSquares(problem, lo);
    iterations += solve.iterations;
    for (size_t k = 0; k < f.free.size(); ++k) parameters[k].initial = solve.parameters[0][k];
    // Converged at the weights of its own start without a step: a fixed point of the reweighting.
    const bool fixed_point = reweightings > 0 && solve.iterations == 0;
    if (o.loss == "none" || solve.status != solvers::SolverStatus::kConverged || fixed_point) break;
    if (reweightings == kMaxReweightings) {
      solve.status = solvers::SolverStatus::kIterationLimit;
      solve.termination = "the loss's weights still moved after " + std::to_string(kMaxReweightings) +
                          " reweightings (last solve: " + solve.termination + ")";
      break;
    }
    const std::vector<double> full = f.Full(solve.parameters[0].data());
    double moved = 0.0;
    for (size_t i = 0; i < samples.size(); ++i) {
      const double w = loss_weight(f.Unweighted(full.data(), samples[i]));
      moved = std::max(moved, std::abs(w - (*weights)[i]));
      (*weights)[i] = w;
    }
    // The weights the converged solve used are the weights at its end: that solve was the robust
    // problem's (and a restart there could not tell; at zero residual it would only see round-off).
    if (moved <= kWeightsUnchanged) break;
    ++reweightings;
  }
  m.coefficients = f.Full(solve.parameters[0].data());
  out.samples = static_cast<int>(samples.size());
  out.iterations = iterations;
  out.reweightings = reweightings;
  out.final_cost = robust_cost(m.coefficients);
  out.status = solve.status;
  out.optimality = solve.optimality;
  out.optimality_tolerance = solve.optimality_tolerance;
  out.termination = solve.termination + (o.loss == "none" ? "" : ", after " + std::to_string(reweightings) +
                                                                      " reweightings (" + o.loss + " loss)");
  for (const solvers::ActiveBound& a : solve.active_bounds) out.at_bound.push_back(a.name);
  return out;
}

double PredictRop(const RopModel& m, const RopSample& s) {
  return std::exp(LogRop(m.kind, m.coefficients.data(), s, m.bit_diameter, m.normals)) * units::kFeetPerHour;
}

model::BourgoyneYoungCoefficients ToBourgoyneYoung(const RopModel& m) {
  if (m.kind != RopModelKind::kBourgoyneYoung || m.coefficients.size() != 8) {
    throw InputError("ROP model: only a Bourgoyne-Young model gives a1 ... a8");
  }
  model::BourgoyneYoungCoefficients c;
  std::copy(m.coefficients.begin(), m.coefficients.end(), c.a.begin());
  return c;
}

RopScore ScoreRop(const RopModel& m, const std::vector<RopSample>& samples) {
  RopScore s;
  s.samples = static_cast<int>(samples.size());
  if (samples.size() < 2) throw InputError("ROP score: fewer than 2 samples");
  double mean = 0.0, mean_log = 0.0;
  for (const RopSample& x : samples) mean += x.rop, mean_log += std::log(x.rop);
  mean /= samples.size();
  mean_log /= samples.size();
  double sse = 0, sst = 0, sse_log = 0, sst_log = 0;
  for (const RopSample& x : samples) {
    const double p = PredictRop(m, x);
    sse += (x.rop - p) * (x.rop - p);
    sst += (x.rop - mean) * (x.rop - mean);
    sse_log += std::pow(std::log(x.rop) - std::log(p), 2);
    sst_log += std::pow(std::log(x.rop) - mean_log, 2);
  }
  s.r2 = sst > 0 ? 1.0 - sse / sst : 0.0;
  s.r2_log = sst_log > 0 ? 1.0 - sse_log / sst_log : 0.0;
  s.rmse = std::sqrt(sse / samples.size());
  return s;
}

}  // namespace derrick::identification
