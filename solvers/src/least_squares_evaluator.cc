#include "least_squares_evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "derrick/solvers/jet_cost_function.h"
#include "distributed_protocol.h"

namespace derrick::solvers {

ProblemLayout::ProblemLayout(const LeastSquaresProblem& problem) {
  for (size_t g = 0; g < problem.parameter_sets.size(); ++g) {
    offset.push_back(num_variables);
    size.push_back(static_cast<int>(problem.parameter_sets[g].parameters.size()));
    num_variables += size.back();
  }
  lower.resize(num_variables);
  upper.resize(num_variables);
  scale.resize(num_variables);
  initial.resize(num_variables);
  lower_p.resize(num_variables);
  upper_p.resize(num_variables);
  for (size_t g = 0; g < problem.parameter_sets.size(); ++g) {
    const auto& params = problem.parameter_sets[g].parameters;
    for (size_t i = 0; i < params.size(); ++i) {
      const int j = offset[g] + static_cast<int>(i);
      scale[j] = params[i].scale;
      lower_p[j] = params[i].lower;
      upper_p[j] = params[i].upper;
      lower[j] = params[i].lower / params[i].scale;
      upper[j] = params[i].upper / params[i].scale;
      // The start exactly on a bound stays exactly on it in z, so the active set sees it there.
      initial[j] = params[i].initial == params[i].lower   ? lower[j]
                   : params[i].initial == params[i].upper ? upper[j]
                                                          : std::clamp(params[i].initial / params[i].scale, lower[j], upper[j]);
      names.push_back(params[i].name);
      gain_set_of.push_back(static_cast<int>(g));
    }
  }
}

std::vector<std::vector<double>> ProblemLayout::ToParameters(const Eigen::VectorXd& z) const {
  std::vector<std::vector<double>> p(offset.size());
  for (size_t g = 0; g < offset.size(); ++g) {
    for (int i = 0; i < size[g]; ++i) {
      const int j = offset[g] + i;
      // z on a bound maps to the bound as given, whatever scale·(bound/scale) rounds to, and a
      // value next to it cannot round past it.
      p[g].push_back(z[j] <= lower[j] ? lower_p[j] : z[j] >= upper[j] ? upper_p[j]
                                                                      : std::clamp(scale[j] * z[j], lower_p[j], upper_p[j]));
    }
  }
  return p;
}

ProblemEvaluator::ProblemEvaluator(const LeastSquaresProblem& problem, const ProblemLayout& layout,
                                   const LeastSquaresOptions& options)
    : problem_(problem),
      layout_(layout),
      threads_(std::max(1, options.threads)),
      shared_(options.distribute && distributed::Active() && distributed::Rank() == 0 && !distributed::InsideItems()) {
  const int blocks = static_cast<int>(problem.blocks.size());
  // Threads beyond one per block go to the Jet passes (or difference columns) within each block.
  const int inner = std::max(1, threads_ / blocks);
  for (const ResidualBlock& b : problem.blocks) {
    const int g = b.parameter_set;
    std::vector<double> scales(layout.scale.data() + layout.offset[g],
                               layout.scale.data() + layout.offset[g] + layout.size[g]);
    if (options.derivatives == Derivatives::kAutomatic) {
      costs_.emplace_back(new JetCostFunction(*b.model, scales, b.weight, inner));
    } else {
      costs_.emplace_back(NewCentralDifferenceCostFunction(*b.model, scales, b.weight, inner));
    }
  }
}

ProblemEvaluator::~ProblemEvaluator() = default;

bool ProblemEvaluator::EvaluateBlock(int b, const Eigen::VectorXd& z, Eigen::VectorXd& residuals,
                                     RowMajorMatrix* jacobian) const {
  const ResidualBlock& block = problem_.blocks[b];
  const int g = block.parameter_set;
  residuals.resize(block.model->num_residuals());
  const double* parameters[] = {z.data() + layout_.offset[g]};
  double* jacobians[] = {nullptr};
  if (jacobian) {
    jacobian->resize(block.model->num_residuals(), layout_.size[g]);
    jacobians[0] = jacobian->data();
  }
  return costs_[b]->Evaluate(parameters, residuals.data(), jacobian ? jacobians : nullptr);
}

bool ProblemEvaluator::Evaluate(const Eigen::VectorXd& z, bool with_jacobian, Evaluation* out) {
  const auto start = std::chrono::steady_clock::now();
  const int blocks = static_cast<int>(problem_.blocks.size());
  out->z = z;
  out->residuals.resize(blocks);
  out->block_costs.assign(blocks, 0.0);
  if (with_jacobian) out->jacobians.resize(blocks);
  std::vector<char> ok(blocks, 1);
  if (shared_) {
    EvaluateShared(z, with_jacobian, out, ok);
  } else {
    std::atomic<int> next{0};
    auto work = [&] {
      for (int b = next++; b < blocks; b = next++) {
        ok[b] = EvaluateBlock(b, z, out->residuals[b], with_jacobian ? &out->jacobians[b] : nullptr);
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < std::min(threads_, blocks); ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  for (int b = 0; b < blocks; ++b) {
    if (ok[b]) out->block_costs[b] = out->residuals[b].squaredNorm();
  }
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  (with_jacobian ? jacobian_evaluations_ : residual_evaluations_)++;
  failed_block_ = -1;
  for (int b = 0; b < blocks; ++b) {
    if (!ok[b]) {
      failed_block_ = b;
      return false;
    }
  }
  out->has_jacobian = with_jacobian;
  double cost = 0.0;
  for (double c : out->block_costs) cost += c;
  for (const SmoothnessLink& l : problem_.links) {
    const int n = layout_.size[l.first];
    cost += l.weight * (z.segment(layout_.offset[l.first], n) - z.segment(layout_.offset[l.second], n)).squaredNorm();
  }
  out->cost = cost;
  return std::isfinite(cost);
}

void ProblemEvaluator::EvaluateShared(const Eigen::VectorXd& z, bool with_jacobian, Evaluation* out, std::vector<char>& ok) {
  namespace dist = distributed;
  const int blocks = static_cast<int>(problem_.blocks.size());
  dist::CountEvaluation();
  // Blocks go out one at a time to whichever rank is free (this rank's threads take from the same
  // counter), so a slow scenario does not hold the others back. Each block lands where a
  // one-process run computes it: which rank evaluated it changes nothing.
  std::atomic<int> next{0};
  auto work = [&] {
    for (int b = next++; b < blocks; b = next++) ok[b] = EvaluateBlock(b, z, out->residuals[b], with_jacobian ? &out->jacobians[b] : nullptr);
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < std::min(threads_, blocks); ++w) pool.emplace_back(work);
  int outstanding = 0;
  const auto hand_out = [&](int rank) {
    const int b = next++;
    if (b >= blocks) return;
    dist::ByteWriter w;
    w.Put(b);
    w.Put(with_jacobian);
    w.Put(z.data(), static_cast<size_t>(z.size()));
    dist::Send(rank, dist::kTagBlock, w.bytes());
    ++outstanding;
  };
  // Each rank evaluates on as many threads as this one (the launch gives every rank the same
  // --threads): one block per thread. A block queued ahead would save a round trip of ~0.1 ms but
  // leave up to a block per thread unbalanced at the end of every evaluation (measured: 0.3 s of a
  // 1.2-s solve of 16 blocks on 2 ranks).
  for (int ahead = 0; ahead < threads_; ++ahead) {
    for (int r = 1; r < dist::Size(); ++r) hand_out(r);
  }
  std::exception_ptr error;
  while (outstanding > 0) {
    const dist::Transport::Message m = dist::Receive();
    --outstanding;
    try {
      if (m.tag != dist::kTagBlockResult) throw std::logic_error("distributed: rank 0 received tag " + std::to_string(m.tag) + " while it expected a block's result");
      dist::ByteReader in(m.bytes);
      const int b = in.Get<int>();
      if (b < 0 || b >= blocks) throw std::logic_error("distributed: a result for a block that does not exist");
      ok[b] = in.Get<bool>();
      if (ok[b]) {
        const ResidualBlock& block = problem_.blocks[b];
        const int rows = block.model->num_residuals(), cols = layout_.size[block.parameter_set];
        out->residuals[b].resize(rows);
        in.GetDoubles(out->residuals[b].data(), static_cast<size_t>(rows));
        if (with_jacobian) {
          out->jacobians[b].resize(rows, cols);
          in.GetDoubles(out->jacobians[b].data(), static_cast<size_t>(rows) * static_cast<size_t>(cols));
        }
      }
    } catch (...) {
      if (!error) error = std::current_exception();
    }
    hand_out(m.source);
  }
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

Eigen::VectorXd Gradient(const LeastSquaresProblem& problem, const ProblemLayout& layout, const Evaluation& e) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(layout.num_variables);
  for (size_t b = 0; b < problem.blocks.size(); ++b) {
    const int set = problem.blocks[b].parameter_set;
    g.segment(layout.offset[set], layout.size[set]).noalias() += e.jacobians[b].transpose() * e.residuals[b];
  }
  for (const SmoothnessLink& l : problem.links) {
    const int n = layout.size[l.first];
    const Eigen::VectorXd d = l.weight * (e.z.segment(layout.offset[l.first], n) - e.z.segment(layout.offset[l.second], n));
    g.segment(layout.offset[l.first], n) += d;
    g.segment(layout.offset[l.second], n) -= d;
  }
  return g;
}

namespace {

// A component of ∂f/∂z that a bound stops: at the lower bound a positive one (the cost would fall
// only by leaving the box downward), at the upper bound a negative one.
bool HeldByBound(const ProblemLayout& layout, const Eigen::VectorXd& z, const Eigen::VectorXd& gradient, int i) {
  return (z[i] <= layout.lower[i] && gradient[i] > 0.0) || (z[i] >= layout.upper[i] && gradient[i] < 0.0);
}

double CostScale(double cost, double cost_floor) {
  return std::max({cost, cost_floor, std::numeric_limits<double>::min()});
}

}  // namespace

double CostFloor(double initial_cost, const Eigen::VectorXd& initial_gradient) {
  const double g0 = initial_gradient.size() > 0 ? 2.0 * initial_gradient.lpNorm<Eigen::Infinity>() : 0.0;
  return std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(initial_cost, g0);
}

double Optimality(const ProblemLayout& layout, const Eigen::VectorXd& z, const Eigen::VectorXd& gradient, double cost,
                  double cost_floor) {
  double worst = 0.0;
  for (int i = 0; i < layout.num_variables; ++i) {
    if (layout.lower[i] == layout.upper[i] || HeldByBound(layout, z, gradient, i)) continue;
    worst = std::max(worst, std::abs(gradient[i]));
  }
  return 2.0 * worst / CostScale(cost, cost_floor);
}

std::vector<ActiveBound> ActiveBounds(const ProblemLayout& layout, const Eigen::VectorXd& z,
                                      const Eigen::VectorXd& gradient, double cost, double cost_floor) {
  std::vector<ActiveBound> out;
  for (int i = 0; i < layout.num_variables; ++i) {
    const bool at_lower = z[i] <= layout.lower[i], at_upper = z[i] >= layout.upper[i];
    if (!at_lower && !at_upper) continue;
    ActiveBound a;
    a.parameter_set = layout.gain_set_of[i];
    a.index = i - layout.offset[a.parameter_set];
    a.name = layout.names[i];
    a.upper = at_upper && !at_lower;
    a.multiplier = 2.0 * std::abs(gradient[i]) / CostScale(cost, cost_floor);
    a.consistent = layout.lower[i] == layout.upper[i] || gradient[i] == 0.0 || HeldByBound(layout, z, gradient, i);
    out.push_back(a);
  }
  return out;
}

}  // namespace derrick::solvers
