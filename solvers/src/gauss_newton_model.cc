#include "gauss_newton_model.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/CholmodSupport>
#include <Eigen/QR>
#include <Eigen/SparseCore>

namespace derrick::solvers {
namespace {

std::vector<int> Indices(const std::vector<bool>& free, bool wanted) {
  std::vector<int> out;
  for (size_t i = 0; i < free.size(); ++i) {
    if (free[i] == wanted) out.push_back(static_cast<int>(i));
  }
  return out;
}

// Rows of the stacked Jacobian: every block's residuals at its parameter set's columns, then each
// smoothness link's √w·(z_a − z_c).
int StackedRows(const LeastSquaresProblem& problem, const ProblemLayout& layout) {
  int rows = 0;
  for (const ResidualBlock& b : problem.blocks) rows += b.model->num_residuals();
  for (const SmoothnessLink& l : problem.links) rows += layout.size[l.first];
  return rows;
}

class DenseQrModel final : public GaussNewtonModel {
 public:
  DenseQrModel(const LeastSquaresProblem& problem, const ProblemLayout& layout)
      : problem_(problem), layout_(layout), stacked_(StackedRows(problem, layout), layout.num_variables) {}

  void Build(const Evaluation& e) override {
    const int n = layout_.num_variables;
    stacked_.setZero();
    Eigen::VectorXd r(stacked_.rows());
    int row = 0;
    for (size_t b = 0; b < problem_.blocks.size(); ++b) {
      const int g = problem_.blocks[b].parameter_set;
      const int m = static_cast<int>(e.residuals[b].size());
      stacked_.block(row, layout_.offset[g], m, layout_.size[g]) = e.jacobians[b];
      r.segment(row, m) = e.residuals[b];
      row += m;
    }
    for (const SmoothnessLink& l : problem_.links) {
      const int size = layout_.size[l.first];
      const double w = std::sqrt(l.weight);
      for (int i = 0; i < size; ++i) {
        stacked_(row + i, layout_.offset[l.first] + i) = w;
        stacked_(row + i, layout_.offset[l.second] + i) = -w;
        r[row + i] = w * (e.z[layout_.offset[l.first] + i] - e.z[layout_.offset[l.second] + i]);
      }
      row += size;
    }
    diagonal_ = stacked_.colwise().squaredNorm().transpose();
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(stacked_);
    r.applyOnTheLeft(qr.householderQ().adjoint());
    qtr_ = r.head(n);
    rfactor_ = stacked_.topRows(n).triangularView<Eigen::Upper>();
  }

  double Curvature(const Eigen::VectorXd& s) const override { return (rfactor_ * s).squaredNorm(); }
  Eigen::VectorXd Product(const Eigen::VectorXd& s) const override { return rfactor_.transpose() * (rfactor_ * s); }

  bool Solve(double mu, const Eigen::VectorXd& damping, const std::vector<bool>& free, const Eigen::VectorXd&,
             Eigen::VectorXd& s) override {
    const std::vector<int> f = Indices(free, true);
    const int k = static_cast<int>(f.size());
    if (k == 0) return true;
    Eigen::VectorXd fixed = s;
    for (int i : f) fixed[i] = 0.0;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(rfactor_.rows() + k, k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(rfactor_.rows() + k);
    rhs.head(rfactor_.rows()) = -(qtr_ + rfactor_ * fixed);
    for (int c = 0; c < k; ++c) {
      a.col(c).head(rfactor_.rows()) = rfactor_.col(f[c]);
      a(rfactor_.rows() + c, c) = std::sqrt(mu * damping[f[c]]);
    }
    const Eigen::VectorXd x = a.householderQr().solve(rhs);
    if (!x.allFinite()) return false;
    for (int c = 0; c < k; ++c) s[f[c]] = x[c];
    return true;
  }

 private:
  const LeastSquaresProblem& problem_;
  const ProblemLayout& layout_;
  Eigen::MatrixXd stacked_;
  Eigen::MatrixXd rfactor_;
  Eigen::VectorXd qtr_;
};

// JᵀJ block by block: each block's J_bᵀJ_b lands on its parameter set's diagonal block, each link adds
// w·[I −I; −I I] on its two parameter sets.
template <class AddEntry>
void ForEachNormalEntry(const LeastSquaresProblem& problem, const ProblemLayout& layout, const Evaluation& e,
                        AddEntry add) {
  for (size_t b = 0; b < problem.blocks.size(); ++b) {
    const int g = problem.blocks[b].parameter_set, o = layout.offset[g];
    const Eigen::MatrixXd jtj = e.jacobians[b].transpose() * e.jacobians[b];
    for (int i = 0; i < jtj.rows(); ++i) {
      for (int j = 0; j < jtj.cols(); ++j) add(o + i, o + j, jtj(i, j));
    }
  }
  for (const SmoothnessLink& l : problem.links) {
    const int a = layout.offset[l.first], c = layout.offset[l.second];
    for (int i = 0; i < layout.size[l.first]; ++i) {
      add(a + i, a + i, l.weight);
      add(c + i, c + i, l.weight);
      add(a + i, c + i, -l.weight);
      add(c + i, a + i, -l.weight);
    }
  }
}

class DenseNormalModel final : public GaussNewtonModel {
 public:
  DenseNormalModel(const LeastSquaresProblem& problem, const ProblemLayout& layout) : problem_(problem), layout_(layout) {}

  void Build(const Evaluation& e) override {
    hessian_ = Eigen::MatrixXd::Zero(layout_.num_variables, layout_.num_variables);
    ForEachNormalEntry(problem_, layout_, e, [&](int i, int j, double v) { hessian_(i, j) += v; });
    diagonal_ = hessian_.diagonal();
  }

  double Curvature(const Eigen::VectorXd& s) const override { return s.dot(hessian_ * s); }
  Eigen::VectorXd Product(const Eigen::VectorXd& s) const override { return hessian_ * s; }

  bool Solve(double mu, const Eigen::VectorXd& damping, const std::vector<bool>& free, const Eigen::VectorXd& gradient,
             Eigen::VectorXd& s) override {
    const std::vector<int> f = Indices(free, true);
    const int k = static_cast<int>(f.size());
    if (k == 0) return true;
    Eigen::VectorXd fixed = s;
    for (int i : f) fixed[i] = 0.0;
    const Eigen::VectorXd coupled = hessian_ * fixed;
    Eigen::MatrixXd a(k, k);
    Eigen::VectorXd rhs(k);
    for (int r = 0; r < k; ++r) {
      for (int c = 0; c < k; ++c) a(r, c) = hessian_(f[r], f[c]);
      a(r, r) += mu * damping[f[r]];
      rhs[r] = -(gradient[f[r]] + coupled[f[r]]);
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(a);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd x = ldlt.solve(rhs);
    if (!x.allFinite()) return false;
    for (int r = 0; r < k; ++r) s[f[r]] = x[r];
    return true;
  }

 private:
  const LeastSquaresProblem& problem_;
  const ProblemLayout& layout_;
  Eigen::MatrixXd hessian_;
};

class SparseNormalModel final : public GaussNewtonModel {
 public:
  SparseNormalModel(const LeastSquaresProblem& problem, const ProblemLayout& layout) : problem_(problem), layout_(layout) {}

  void Build(const Evaluation& e) override {
    std::vector<Eigen::Triplet<double>> entries;
    ForEachNormalEntry(problem_, layout_, e, [&](int i, int j, double v) { entries.emplace_back(i, j, v); });
    hessian_.resize(layout_.num_variables, layout_.num_variables);
    hessian_.setFromTriplets(entries.begin(), entries.end());
    hessian_.makeCompressed();
    diagonal_ = hessian_.diagonal();
  }

  double Curvature(const Eigen::VectorXd& s) const override { return s.dot(hessian_ * s); }
  Eigen::VectorXd Product(const Eigen::VectorXd& s) const override { return hessian_ * s; }

  bool Solve(double mu, const Eigen::VectorXd& damping, const std::vector<bool>& free, const Eigen::VectorXd& gradient,
             Eigen::VectorXd& s) override {
    Eigen::VectorXd fixed = s;
    for (size_t i = 0; i < free.size(); ++i) {
      if (free[i]) fixed[i] = 0.0;
    }
    const Eigen::VectorXd coupled = hessian_ * fixed;
    // Same pattern every time: fixed variables keep their entries as explicit zeros and a unit
    // diagonal, so CHOLMOD's symbolic analysis of the first solve serves all of them.
    Eigen::SparseMatrix<double> k = hessian_;
    for (int c = 0; c < k.outerSize(); ++c) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(k, c); it; ++it) {
        const int r = static_cast<int>(it.row());
        if (!free[r] || !free[c]) {
          it.valueRef() = r == c ? 1.0 : 0.0;
        } else if (r == c) {
          it.valueRef() += mu * damping[r];
        }
      }
    }
    Eigen::VectorXd rhs(s.size());
    for (int i = 0; i < s.size(); ++i) rhs[i] = free[i] ? -(gradient[i] + coupled[i]) : s[i];
    if (!analysed_) {
      cholesky_.analyzePattern(k);
      analysed_ = true;
    }
    cholesky_.factorize(k);
    if (cholesky_.info() != Eigen::Success) return false;
    const Eigen::VectorXd x = cholesky_.solve(rhs);
    if (!x.allFinite()) return false;
    for (int i = 0; i < s.size(); ++i) {
      if (free[i]) s[i] = x[i];
    }
    return true;
  }

 private:
  const LeastSquaresProblem& problem_;
  const ProblemLayout& layout_;
  Eigen::SparseMatrix<double> hessian_;
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> cholesky_;
  bool analysed_ = false;
};

}  // namespace

std::unique_ptr<GaussNewtonModel> MakeGaussNewtonModel(LinearSolver solver, const LeastSquaresProblem& problem,
                                                       const ProblemLayout& layout) {
  switch (solver) {
    case LinearSolver::kDenseQr: return std::make_unique<DenseQrModel>(problem, layout);
    case LinearSolver::kDenseNormalCholesky: return std::make_unique<DenseNormalModel>(problem, layout);
    case LinearSolver::kSparseNormalCholesky: return std::make_unique<SparseNormalModel>(problem, layout);
  }
  return std::make_unique<DenseQrModel>(problem, layout);
}

}  // namespace derrick::solvers
