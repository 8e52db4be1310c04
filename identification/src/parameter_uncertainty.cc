#include "derrick/identification/parameter_uncertainty.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "derrick/input_error.h"
#include "derrick/number_format.h"

namespace derrick::identification {

ParameterUncertainty EstimateUncertainty(const std::vector<std::string>& names, const std::vector<double>& values,
                                         const std::vector<double>& jacobian, const std::vector<double>& residuals,
                                         const UncertaintyOptions& options) {
  const int p = static_cast<int>(names.size());
  const int m = static_cast<int>(residuals.size());
  if (static_cast<int>(values.size()) != p || static_cast<int>(jacobian.size()) != m * p) {
    throw InputError("parameter uncertainty: sizes do not match (" + std::to_string(p) + " parameters, " +
                     std::to_string(m) + " residuals, " + std::to_string(jacobian.size()) + " Jacobian entries)");
  }
  if (m <= p) {
    throw InputError("parameter uncertainty: " + std::to_string(m) + " residuals for " + std::to_string(p) +
                     " parameters leave no degree of freedom for the noise variance");
  }
  for (double v : jacobian) {
    if (!std::isfinite(v)) throw InputError("parameter uncertainty: the Jacobian has a non-finite entry");
  }
  ParameterUncertainty u;
  u.names = names;
  u.values = values;
  u.residuals = m;
  double ssr = 0;
  for (double r : residuals) ssr += r * r;
  u.residual_variance = ssr / (m - p);

  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobian.data(), m, p);
  Eigen::VectorXd norms = J.colwise().norm().transpose();
  for (int j = 0; j < p; ++j) {
    if (!(norms[j] > 0)) {
      u.warnings.push_back("'" + names[j] + "' has no effect on the residuals: it is not identifiable from these data");
      norms[j] = 1.0;
    }
  }
  // The singular values and right vectors of the scaled Jacobian are those of R in its QR
  // factorisation: a blocked Householder QR of the m x p matrix, then the SVD of the p x p R.
  // JacobiSVD of the tall matrix itself took 0.3 s of a 1.6-s fit of 100 000 samples.
  Eigen::MatrixXd scaled = J * norms.cwiseInverse().asDiagonal();
  Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(scaled);
  const Eigen::MatrixXd r = qr.matrixQR().topRows(p).triangularView<Eigen::Upper>();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(r, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  u.singular_values.assign(s.data(), s.data() + s.size());
  const double smax = s.size() > 0 ? s[0] : 0.0;
  u.rank = 0;
  for (int i = 0; i < s.size(); ++i) u.rank += s[i] > options.rank_tolerance * smax ? 1 : 0;
  u.condition = s.size() > 0 && s[s.size() - 1] > 0 ? smax / s[s.size() - 1] : INFINITY;

  // Σ = s²·D⁻¹·V·S⁻²·Vᵀ·D⁻¹ over the determined directions.
  const Eigen::MatrixXd& V = svd.matrixV();
  Eigen::MatrixXd inner = Eigen::MatrixXd::Zero(p, p);
  for (int i = 0; i < u.rank; ++i) inner += V.col(i) * V.col(i).transpose() / (s[i] * s[i]);
  const Eigen::MatrixXd cov = u.residual_variance * norms.cwiseInverse().asDiagonal() * inner *
                              norms.cwiseInverse().asDiagonal();
  u.covariance.assign(p, std::vector<double>(p));
  u.correlation.assign(p, std::vector<double>(p));
  for (int i = 0; i < p; ++i) {
    const double sd = std::sqrt(std::max(0.0, cov(i, i)));
    u.standard_deviations.push_back(sd);
    u.lower95.push_back(values[i] - 1.96 * sd);
    u.upper95.push_back(values[i] + 1.96 * sd);
  }
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      u.covariance[i][j] = cov(i, j);
      const double d = u.standard_deviations[i] * u.standard_deviations[j];
      u.correlation[i][j] = d > 0 ? cov(i, j) / d : (i == j ? 1.0 : 0.0);
    }
  }
  if (u.rank < p) {
    // The undetermined direction: the parameters that carry it.
    for (int k = u.rank; k < p; ++k) {
      std::string who;
      for (int j = 0; j < p; ++j) {
        if (std::abs(V(j, k)) > 0.2) who += (who.empty() ? "'" : ", '") + names[j] + "'";
      }
      // smax = 0: no parameter moves the residuals at all (a model whose output is 0 whatever
      // its parameters); s[k]/smax was 0/0, printed as nan.
      const std::string size = smax > 0.0 ? "relative singular value " + FormatNumber(s[k] / smax, 3)
                                          : "every singular value 0: no parameter changes the residuals";
      u.warnings.push_back("the Jacobian is rank-deficient (rank " + std::to_string(u.rank) + " of " +
                           std::to_string(p) + ", " + size + "): the data do not determine a combination of " + who +
                           "; fix one of them or add data that separates them");
    }
  }
  for (int i = 0; i < p; ++i) {
    for (int j = i + 1; j < p; ++j) {
      if (std::abs(u.correlation[i][j]) > options.collinear_correlation) {
        u.warnings.push_back("'" + names[i] + "' and '" + names[j] + "' are nearly collinear (correlation " +
                             FormatNumber(u.correlation[i][j], 4) + "): they trade off, and their intervals are wide");
      }
    }
  }
  return u;
}

}  // namespace derrick::identification
