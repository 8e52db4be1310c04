#include "derrick/identification/validation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

// The 0.995 quantile of the standard normal: a two-sided 99 % band.
constexpr double kNormal995 = 2.576;

void CheckFinite(const std::vector<double>& v, const std::string& what, const std::string& where) {
  for (size_t t = 0; t < v.size(); ++t) {
    if (!std::isfinite(v[t])) throw InputError(where + ": " + what + " sample " + std::to_string(t) + " is not finite");
  }
}

void CheckPair(const std::vector<double>& a, const std::vector<double>& b, int skip, const std::string& names,
               const std::string& where) {
  if (a.size() != b.size()) {
    throw InputError(where + ": " + names + " have " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                     " samples, expected equal lengths");
  }
  if (skip < 0 || static_cast<size_t>(skip) >= a.size()) {
    throw InputError(where + ": skip = " + std::to_string(skip) + " leaves no sample of " + std::to_string(a.size()));
  }
  CheckFinite(a, names.substr(0, names.find(' ')), where);
  CheckFinite(b, names.substr(names.rfind(' ') + 1), where);
}

// (1/N) Σ_t a(t)·b(t − τ) over the samples where both exist, for τ of either sign.
double Covariance(const std::vector<double>& a, const std::vector<double>& b, int lag) {
  const int n = static_cast<int>(a.size());
  double sum = 0.0;
  for (int t = std::max(0, lag); t < n && t - lag < n; ++t) sum += a[t] * b[t - lag];
  return sum / n;
}

void CheckLag(int max_lag, int lowest, size_t n, const std::string& where) {
  if (max_lag < lowest || static_cast<size_t>(max_lag) >= n) {
    throw InputError(where + ": max_lag = " + std::to_string(max_lag) + ", expected " + std::to_string(lowest) +
                     " <= max_lag < N = " + std::to_string(n));
  }
}

}  // namespace

double FitPercent(const std::vector<double>& y, const std::vector<double>& yhat, int skip) {
  const std::string where = "fit percent";
  CheckPair(y, yhat, skip, "y and yhat", where);
  double mean = 0.0;
  for (size_t t = static_cast<size_t>(skip); t < y.size(); ++t) mean += y[t];
  mean /= static_cast<double>(y.size() - static_cast<size_t>(skip));
  double err = 0.0, spread = 0.0;
  for (size_t t = static_cast<size_t>(skip); t < y.size(); ++t) {
    err += (y[t] - yhat[t]) * (y[t] - yhat[t]);
    spread += (y[t] - mean) * (y[t] - mean);
  }
  if (!(spread > 0.0)) throw InputError(where + ": the measured output is constant, so the fit is undefined");
  return 100.0 * (1.0 - std::sqrt(err / spread));
}

double RmsError(const std::vector<double>& y, const std::vector<double>& yhat, int skip) {
  CheckPair(y, yhat, skip, "y and yhat", "RMS error");
  double err = 0.0;
  for (size_t t = static_cast<size_t>(skip); t < y.size(); ++t) err += (y[t] - yhat[t]) * (y[t] - yhat[t]);
  return std::sqrt(err / static_cast<double>(y.size() - static_cast<size_t>(skip)));
}

std::vector<double> SimulateModel(const OeModel& model, const std::vector<double>& u,
                                  const std::vector<double>& initial_state) {
  ValidateOeOrders(model.orders, "model simulation");
  if (static_cast<int>(model.b.size()) != model.orders.nb || static_cast<int>(model.f.size()) != model.orders.nf) {
    throw InputError("model simulation: the coefficient counts do not match the orders");
  }
  if (!std::isfinite(model.offset)) throw InputError("model simulation: the offset is not finite");
  CheckFinite(u, "u", "model simulation");
  const double* x0 = InitialStateOrRest(initial_state, InitialStateSize(model.orders), "model simulation");
  const std::vector<double> theta = model.Parameters();
  std::vector<double> y(u.size());
  if (!std::isfinite(model.input_offset)) throw InputError("model simulation: the input offset is not finite");
  std::vector<double> shifted(u);
  for (double& v : shifted) v -= model.input_offset;
  SimulateOe<double, double>(model.orders, theta.data(), shifted.data(), static_cast<int>(u.size()), y.data(), x0);
  for (double& v : y) v += model.offset;
  return y;
}

CorrelationTest ResidualAutocorrelation(const std::vector<double>& e, int max_lag) {
  const std::string where = "residual autocorrelation";
  CheckFinite(e, "e", where);
  CheckLag(max_lag, 1, e.size(), where);
  const double r0 = Covariance(e, e, 0);
  if (!(r0 > 0.0)) throw InputError(where + ": the residual is identically zero");
  CorrelationTest test;
  test.bound = kNormal995 / std::sqrt(static_cast<double>(e.size()));
  for (int lag = 0; lag <= max_lag; ++lag) {
    const double v = Covariance(e, e, lag) / r0;
    test.lags.push_back(lag);
    test.values.push_back(v);
    if (lag > 0 && std::abs(v) > test.bound) ++test.outside;
  }
  return test;
}

CorrelationTest InputResidualCrossCorrelation(const std::vector<double>& u, const std::vector<double>& e, int max_lag) {
  const std::string where = "input-residual cross-correlation";
  CheckPair(u, e, 0, "u and e", where);
  CheckLag(max_lag, 0, e.size(), where);
  const double norm = std::sqrt(Covariance(e, e, 0) * Covariance(u, u, 0));
  if (!(norm > 0.0)) throw InputError(where + ": the residual or the input is identically zero");
  CorrelationTest test;
  test.bound = kNormal995 / std::sqrt(static_cast<double>(e.size()));
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    const double v = Covariance(e, u, lag) / norm;
    test.lags.push_back(lag);
    test.values.push_back(v);
    if (std::abs(v) > test.bound) ++test.outside;
  }
  return test;
}

}  // namespace derrick::identification
