#include "derrick/lti/polynomial.h"

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "derrick/input_error.h"

namespace derrick::lti {

Eigen::VectorXd TrimLeadingZeros(const Eigen::VectorXd& p, double tol) {
  if (p.size() == 0) return Eigen::VectorXd::Zero(1);
  Eigen::Index first = 0;
  while (first + 1 < p.size() && std::abs(p(first)) <= tol) ++first;
  return p.tail(p.size() - first);
}

Eigen::VectorXcd PolyRoots(const Eigen::VectorXd& p) {
  if (!p.allFinite()) throw InputError("polynomial roots: a coefficient is not finite");
  const Eigen::VectorXd q = TrimLeadingZeros(p);
  Eigen::Index last = q.size() - 1;
  Eigen::Index zero_roots = 0;
  while (last > 0 && q(last) == 0.0) {
    --last;
    ++zero_roots;
  }
  // q(0..last) now has a nonzero constant term; its degree is `last`.
  const Eigen::Index degree = last;
  Eigen::VectorXcd roots = Eigen::VectorXcd::Zero(degree + zero_roots);
  if (degree == 0) return roots;
  // Companion matrix of the monic polynomial x^d + c1 x^(d−1) + … + cd: first row −c, subdiagonal ones.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(degree, degree);
  for (Eigen::Index j = 0; j < degree; ++j) companion(0, j) = -q(j + 1) / q(0);
  for (Eigen::Index i = 1; i < degree; ++i) companion(i, i - 1) = 1.0;
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) {
    throw InputError("polynomial roots: the eigenvalue iteration did not converge for degree " +
                     std::to_string(degree));
  }
  roots.head(degree) = solver.eigenvalues();
  return roots;
}

Eigen::VectorXd PolyFromRoots(const Eigen::VectorXcd& roots) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(roots.size() + 1);
  c(0) = 1.0;
  for (Eigen::Index k = 0; k < roots.size(); ++k) {
    // Multiply by (x − r_k) in place, from the back so each coefficient is read before it is overwritten.
    for (Eigen::Index i = k + 1; i >= 1; --i) c(i) -= roots(k) * c(i - 1);
  }
  return c.real();
}

}  // namespace derrick::lti
