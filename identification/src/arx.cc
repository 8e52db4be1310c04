#include "derrick/identification/arx.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/QR>

#include "derrick/identification/denominator.h"
#include "derrick/input_error.h"

namespace derrick::identification {
namespace {

// The first regression row: every regressor a sample of the record, and none before first_sample.
int FirstRow(const OeOrders& o, int first_sample = 0) { return std::max({first_sample, o.nf, o.nk + o.nb - 1}); }

void ValidateInputs(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
                    const ArxOptions& options, const std::string& where) {
  ValidateOeOrders(orders, where);
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    throw InputError(where + ": sample time " + std::to_string(sample_time) + " s, expected a positive time");
  }
  if (options.first_sample < 0) {
    throw InputError(where + ": first_sample must be >= 0, got " + std::to_string(options.first_sample));
  }
  const int first = FirstRow(orders, options.first_sample);
  ValidateExperiments(experiments, first + 1, where);
  int rows = 0;
  for (const Experiment& e : experiments) rows += static_cast<int>(e.u.size()) - first;
  const int unknowns = orders.num_parameters() + (options.constant ? 1 : 0);
  if (rows < unknowns) {
    throw InputError(where + ": " + std::to_string(rows) + " regression rows for " + std::to_string(unknowns) +
                     " parameters, expected more data");
  }
}

// The regressor φ(t) = [u(t−nk) … u(t−nk−nb+1), −w(t−1) … −w(t−nf) (, 1 with a constant)] of every
// row from `first` on of every experiment, where w is y for the ARX regression and the simulated x̂
// for the IV instruments.
Eigen::MatrixXd Regressors(const OeOrders& o, const std::vector<Experiment>& experiments,
                           const std::vector<std::vector<double>>& w, int first, bool constant) {
  int rows = 0;
  for (const Experiment& e : experiments) rows += static_cast<int>(e.u.size()) - first;
  Eigen::MatrixXd phi(rows, o.num_parameters() + (constant ? 1 : 0));
  int row = 0;
  for (size_t e = 0; e < experiments.size(); ++e) {
    const std::vector<double>& u = experiments[e].u;
    for (int t = first; t < static_cast<int>(u.size()); ++t, ++row) {
      for (int j = 0; j < o.nb; ++j) phi(row, j) = u[t - o.nk - j];
      for (int i = 1; i <= o.nf; ++i) phi(row, o.nb + i - 1) = -w[e][t - i];
      if (constant) phi(row, o.num_parameters()) = 1.0;
    }
  }
  return phi;
}

Eigen::VectorXd Targets(const std::vector<Experiment>& experiments, int first) {
  std::vector<double> y;
  for (const Experiment& e : experiments) y.insert(y.end(), e.y.begin() + first, e.y.end());
  return Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
}

// Unit-norm column scales: outputs of 1e-5 next to inputs of 1e2 would otherwise make the
// rank-revealing pivoting of the QR call a well-determined column negligible.
Eigen::VectorXd ColumnScales(const Eigen::MatrixXd& m) {
  Eigen::VectorXd s = m.colwise().norm().transpose();
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    if (!(s(j) > 0.0)) s(j) = 1.0;  // an all-zero column: left for the rank check to report
  }
  return s;
}

// Solves min ‖M x − r‖ (square or tall M) by column-pivoting QR after unit column scaling, and
// throws when M is rank deficient: the data do not determine the parameters.
Eigen::VectorXd SolveScaled(const Eigen::MatrixXd& m, const Eigen::VectorXd& r, const std::string& where) {
  const Eigen::VectorXd s = ColumnScales(m);
  const Eigen::MatrixXd scaled = m * s.cwiseInverse().asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  if (qr.rank() < m.cols()) {
    throw InputError(where + ": the regression has rank " + std::to_string(qr.rank()) + " for " +
                     std::to_string(m.cols()) +
                     " parameters: the input does not excite the model (constant or too few distinct values)");
  }
  return qr.solve(r).cwiseQuotient(s);
}

OeModel ToModel(const OeOrders& o, const Eigen::VectorXd& theta, double sample_time) {
  OeModel m;
  m.orders = o;
  m.sample_time = sample_time;
  m.b.assign(theta.data(), theta.data() + o.nb);
  m.f.assign(theta.data() + o.nb, theta.data() + o.nb + o.nf);
  return m;
}

OeModel Arx(const OeOrders& o, const std::vector<Experiment>& experiments, double sample_time,
            const ArxOptions& options = {}) {
  std::vector<std::vector<double>> y;
  for (const Experiment& e : experiments) y.push_back(e.y);
  const int first = FirstRow(o, options.first_sample);
  // ToModel reads B and F only: the constant, if any, is the last unknown.
  return ToModel(o,
                 SolveScaled(Regressors(o, experiments, y, first, options.constant), Targets(experiments, first),
                             "ARX fit"),
                 sample_time);
}

}  // namespace

OeModel FitArx(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time) {
  return FitArx(orders, experiments, sample_time, ArxOptions{});
}

OeModel FitArx(const OeOrders& orders, const std::vector<Experiment>& experiments, double sample_time,
               const ArxOptions& options) {
  ValidateInputs(orders, experiments, sample_time, options, "ARX fit");
  return Arx(orders, experiments, sample_time, options);
}

OeModel FitArx(const OeOrders& orders, const std::vector<double>& u, const std::vector<double>& y, double sample_time) {
  return FitArx(orders, std::vector<Experiment>{{u, y}}, sample_time);
}

OeModel FitInstrumentalVariables(const OeOrders& orders, const std::vector<Experiment>& experiments,
                                 double sample_time) {
  ValidateInputs(orders, experiments, sample_time, ArxOptions{}, "IV fit");
  OeModel arx = Arx(orders, experiments, sample_time);
  arx.f = ReflectUnstablePoles(arx.f);
  const std::vector<double> theta = arx.Parameters();
  std::vector<std::vector<double>> x(experiments.size());
  for (size_t e = 0; e < experiments.size(); ++e) {
    const std::vector<double>& u = experiments[e].u;
    x[e].resize(u.size());
    SimulateOe<double, double>(orders, theta.data(), u.data(), static_cast<int>(u.size()), x[e].data());
  }
  std::vector<std::vector<double>> y;
  for (const Experiment& e : experiments) y.push_back(e.y);
  const Eigen::MatrixXd phi = Regressors(orders, experiments, y, FirstRow(orders), false);
  const Eigen::MatrixXd zeta = Regressors(orders, experiments, x, FirstRow(orders), false);
  // Scale ζ's columns too, so the normal-like matrix ζᵀφ is balanced on both sides.
  const Eigen::VectorXd sz = ColumnScales(zeta);
  const Eigen::MatrixXd zt = sz.cwiseInverse().asDiagonal() * zeta.transpose();
  return ToModel(orders, SolveScaled(zt * phi, zt * Targets(experiments, FirstRow(orders)), "IV fit"), sample_time);
}

OeModel FitInstrumentalVariables(const OeOrders& orders, const std::vector<double>& u, const std::vector<double>& y,
                                 double sample_time) {
  return FitInstrumentalVariables(orders, std::vector<Experiment>{{u, y}}, sample_time);
}

}  // namespace derrick::identification
