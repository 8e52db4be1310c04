#include "derrick/identification/rop_fit.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/ceres.h>

#include "derrick/input_error.h"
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

struct LogResidual {
  RopModelKind kind;
  RopSample sample;
  double bit_diameter;
  model::BourgoyneYoungNormals normals;
  template <typename T>
  bool operator()(const T* c, T* r) const {
    r[0] = T(std::log(sample.rop / units::kFeetPerHour)) - LogRop(kind, c, sample, bit_diameter, normals);
    return true;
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

  double c[kMaxCoefficients];
  std::copy(m.coefficients.begin(), m.coefficients.end(), c);
  ceres::Problem problem;
  for (const RopSample& s : samples) {
    ceres::CostFunction* cost = nullptr;
    const LogResidual r{kind, s, o.bit_diameter, o.normals};
    switch (nc) {
      case 2: cost = new ceres::AutoDiffCostFunction<LogResidual, 1, 2>(new LogResidual(r)); break;
      case 3: cost = new ceres::AutoDiffCostFunction<LogResidual, 1, 3>(new LogResidual(r)); break;
      default: cost = new ceres::AutoDiffCostFunction<LogResidual, 1, 8>(new LogResidual(r)); break;
    }
    ceres::LossFunction* loss = o.loss == "huber"    ? static_cast<ceres::LossFunction*>(new ceres::HuberLoss(o.loss_scale))
                                : o.loss == "cauchy" ? new ceres::CauchyLoss(o.loss_scale)
                                                     : nullptr;
    problem.AddResidualBlock(cost, loss, c);
  }
  std::vector<int> held;
  for (size_t i = 0; i < nc; ++i) {
    if (!m.estimated[i]) held.push_back(static_cast<int>(i));
  }
  if (!held.empty()) problem.SetManifold(c, new ceres::SubsetManifold(static_cast<int>(nc), held));
  for (size_t i = 0; i < nc; ++i) {
    if (!m.estimated[i]) continue;
    problem.SetParameterLowerBound(c, static_cast<int>(i), b.lower[i]);
    problem.SetParameterUpperBound(c, static_cast<int>(i), b.upper[i]);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  m.coefficients.assign(c, c + nc);
  out.samples = static_cast<int>(samples.size());
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.cost = summary.final_cost;
  out.termination = summary.BriefReport();
  for (size_t i = 0; i < nc; ++i) {
    if (!m.estimated[i]) continue;
    const double tol = 1e-9 * std::max(1.0, std::abs(b.upper[i] - b.lower[i]));
    if (c[i] - b.lower[i] < tol || b.upper[i] - c[i] < tol) out.at_bound.push_back(m.names[i]);
  }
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
