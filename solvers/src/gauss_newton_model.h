#pragma once

// Internal to derrick::solvers: the Gauss–Newton model of a least-squares problem at one point,
//   m(s) = ½‖J s + r‖²,
// and the damped, bound-aware step of Levenberg–Marquardt on it:
//   min over the free s_i   ½‖J s + r‖² + ½ μ Σ_free D_i s_i²,   the other s_i fixed,
// in one of three linear-algebra forms:
// - dense QR: J stacked (every block and link) and factored J = QR once per point; each damped
//   solve is then a QR of the small [R_F; √(μD_F)], so no normal equations square cond(J);
// - dense normal Cholesky: JᵀJ (n×n) summed block by block, LDLᵀ of its free part per solve;
// - sparse normal Cholesky: JᵀJ in the block pattern of the parameter sets and links (a schedule),
//   factored by CHOLMOD (supernodal); the pattern is analysed once, fixed variables become identity
//   rows so that it never changes.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "least_squares_evaluator.h"

namespace derrick::solvers {

class GaussNewtonModel {
 public:
  virtual ~GaussNewtonModel() = default;

  /// The model at `e` (which must hold Jacobians); `gradient` = Jᵀr at e.
  virtual void Build(const Evaluation& e) = 0;
  /// ‖J s‖².
  virtual double Curvature(const Eigen::VectorXd& s) const = 0;
  /// JᵀJ s.
  virtual Eigen::VectorXd Product(const Eigen::VectorXd& s) const = 0;
  /// Solves for the free entries of s (free[i] true); the others keep the values they hold in s.
  /// False when the factorisation fails (the caller then raises μ).
  virtual bool Solve(double mu, const Eigen::VectorXd& damping, const std::vector<bool>& free, const Eigen::VectorXd& gradient,
                     Eigen::VectorXd& s) = 0;
  /// diag(JᵀJ), from the last Build.
  const Eigen::VectorXd& diagonal() const { return diagonal_; }

 protected:
  Eigen::VectorXd diagonal_;
};

std::unique_ptr<GaussNewtonModel> MakeGaussNewtonModel(LinearSolver solver, const LeastSquaresProblem& problem,
                                                       const ProblemLayout& layout);

}  // namespace derrick::solvers
