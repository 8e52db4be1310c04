#pragma once

// Internal to derrick::solvers: a LeastSquaresProblem evaluated at a point of the stacked scaled
// variable z (every parameter set's z = p/scale, one after the other), block by block, with the blocks on
// separate threads. Both minimisers (bounded LM and the Ceres check of its end point) use it.

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "derrick/solvers/least_squares.h"

namespace derrick::solvers {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Where each parameter set sits in the stacked z, and the box in z units.
struct ProblemLayout {
  std::vector<int> offset;  ///< per parameter set
  std::vector<int> size;    ///< per parameter set
  int num_variables = 0;
  Eigen::VectorXd lower, upper, scale, initial;  ///< z = p/scale; initial in z units
  Eigen::VectorXd lower_p, upper_p;               ///< the bounds as given, in p units
  std::vector<std::string> names;                ///< per variable
  std::vector<int> gain_set_of;                  ///< per variable

  explicit ProblemLayout(const LeastSquaresProblem& problem);
  /// z → p per parameter set, clamped onto the bounds (round-off of scale·(bound/scale)).
  std::vector<std::vector<double>> ToParameters(const Eigen::VectorXd& z) const;
};

/// The residuals (√w applied) and, when asked, the Jacobians of every block at one z.
struct Evaluation {
  Eigen::VectorXd z;
  std::vector<Eigen::VectorXd> residuals;  ///< per block
  std::vector<RowMajorMatrix> jacobians;   ///< per block: ∂r_b/∂z of its parameter set (m_b × n_g)
  bool has_jacobian = false;
  std::vector<double> block_costs;         ///< w·‖r_b‖²
  double cost = 0.0;                       ///< Σ w·‖r_b‖² + Σ smoothness penalties
};

class ProblemEvaluator final {
 public:
  /// `problem` must outlive this object.
  ProblemEvaluator(const LeastSquaresProblem& problem, const ProblemLayout& layout, const LeastSquaresOptions& options);
  ~ProblemEvaluator();

  /// Fills `out` at z. False when some block cannot be evaluated there (a simulation diverged, a
  /// parameter set the controller rejects); failed_block() then names the first such block.
  bool Evaluate(const Eigen::VectorXd& z, bool with_jacobian, Evaluation* out);
  /// One block at z: its residuals (√w applied) and, when `jacobian` is given, its Jacobian block.
  /// False when it cannot be evaluated there. What Evaluate computes for the block, bit for bit.
  bool EvaluateBlock(int block, const Eigen::VectorXd& z, Eigen::VectorXd& residuals, RowMajorMatrix* jacobian) const;
  int failed_block() const { return failed_block_; }

  int residual_evaluations() const { return residual_evaluations_; }
  int jacobian_evaluations() const { return jacobian_evaluations_; }
  double seconds() const { return seconds_; }

 private:
  /// Under an MPI launch, on rank 0 of a distributed solve: the blocks are shared with the other
  /// ranks (distributed.h) while this rank's threads take their share.
  void EvaluateShared(const Eigen::VectorXd& z, bool with_jacobian, Evaluation* out, std::vector<char>& ok);

  const LeastSquaresProblem& problem_;
  const ProblemLayout& layout_;
  int threads_;
  bool shared_ = false;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;  ///< one per block
  int failed_block_ = -1;
  int residual_evaluations_ = 0, jacobian_evaluations_ = 0;
  double seconds_ = 0.0;
};

/// ∇(½Σr²) = Jᵀr over the stacked z, smoothness links included.
Eigen::VectorXd Gradient(const LeastSquaresProblem& problem, const ProblemLayout& layout, const Evaluation& e);

/// The floor of the optimality measure's denominator, fixed at the start: √ε·max(f0, ‖∂f/∂z‖∞ at
/// the start). It takes over only when a fit reaches zero residual, where the gradient cannot fall
/// below the round-off of its own start: relative to the start's cost or to the start's gradient,
/// whichever is larger (with large scales the gradient is the larger, and a cost-only floor would
/// ask for a gradient below machine precision).
double CostFloor(double initial_cost, const Eigen::VectorXd& initial_gradient);

/// The optimality measure of LeastSquaresResult: max_i |P_i(∂f/∂z_i)| / max(f, cost_floor), with
/// f = Σr² (so ∂f/∂z = 2·gradient), P_i zeroing a component that pushes a variable on a bound outward.
double Optimality(const ProblemLayout& layout, const Eigen::VectorXd& z, const Eigen::VectorXd& gradient, double cost,
                  double cost_floor);

/// The variables of z that sit on a bound, with their scaled multipliers (see ActiveBound).
std::vector<ActiveBound> ActiveBounds(const ProblemLayout& layout, const Eigen::VectorXd& z,
                                      const Eigen::VectorXd& gradient, double cost, double cost_floor);

}  // namespace derrick::solvers
