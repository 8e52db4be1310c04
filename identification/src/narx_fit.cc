// NARX identification (narx_fit.h): FROLS term selection on the one-step-ahead regression, then the
// multi-start (multi_start.h) on the simulation error.

#include "derrick/identification/narx_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>

#include "block_parameterization.h"
#include "derrick/input_error.h"
#include "multi_start.h"
#include "nonlinear_fit_inputs.h"
#include "parameter_layout.h"

namespace derrick::identification {
namespace {

using internal::Experiments;

constexpr int kMaxCandidates = 5000;
// A candidate whose part orthogonal to the chosen terms is this small against its own norm adds
// nothing but round-off: it is collinear with them (a constant among offsets, y(t−1)·1 and y(t−1)).
constexpr double kCollinear = 1e-10;

// The regression rows of every experiment, t ≥ max(max_lag, init): the candidates' values (one
// column each, evaluated on the measured outputs) and the target y(t).
struct Regression {
  Eigen::MatrixXd candidates;
  Eigen::VectorXd target;
};

Regression BuildRegression(const NarxOrders& o, const std::vector<NarxTerm>& terms, const Experiments& u,
                           const Experiments& y, int init) {
  const int first = std::max(o.max_lag(), init);
  int rows = 0;
  for (const auto& e : u) rows += std::max(0, static_cast<int>(e.size()) - first);
  Regression r{Eigen::MatrixXd(rows, static_cast<int>(terms.size())), Eigen::VectorXd(rows)};
  double phi[32];
  int row = 0;
  for (size_t e = 0; e < u.size(); ++e) {
    const std::vector<double>& ye = y[e];
    for (int t = first; t < static_cast<int>(ye.size()); ++t, ++row) {
      FillRegressors(o, [&](int s) { return ye[s]; }, u[e].data(), t, phi);
      for (size_t j = 0; j < terms.size(); ++j) {
        double v = 1.0;
        for (int k : terms[j]) v *= phi[k];
        r.candidates(row, static_cast<int>(j)) = v;
      }
      r.target(row) = ye[t];
    }
  }
  return r;
}

double Criterion(TermCriterion c, double rss, int rows, int terms) {
  const double sigma2 = std::max(rss / rows, 1e-300);
  switch (c) {
    case TermCriterion::kAic:
      return rows * std::log(sigma2) + 2.0 * terms;
    case TermCriterion::kBic:
      return rows * std::log(sigma2) + terms * std::log(static_cast<double>(rows));
    case TermCriterion::kErr:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

void ValidateNarxSpec(const NarxSpec& s, const std::string& where) {
  ValidateNarxOrders(s.orders, where);
  if (s.degree < 1 || s.degree > 5) throw InputError(where + ": degree = " + std::to_string(s.degree) + ", expected 1..5");
  const size_t candidates = CandidateTerms(s.orders, s.degree).size();
  if (candidates > static_cast<size_t>(kMaxCandidates)) {
    throw InputError(where + ": " + std::to_string(candidates) + " candidate terms (ny + nu = " +
                     std::to_string(s.orders.num_regressors()) + ", degree " + std::to_string(s.degree) + "), at most " +
                     std::to_string(kMaxCandidates) + ": lower the lags or the degree");
  }
  if (s.max_terms < 1 || s.max_terms > static_cast<int>(candidates)) {
    throw InputError(where + ": max_terms = " + std::to_string(s.max_terms) + ", expected 1.." + std::to_string(candidates) +
                     " (the candidate terms)");
  }
  if (!(s.err_tolerance > 0.0 && s.err_tolerance < 1.0)) throw InputError(where + ": err_tolerance must be in (0, 1)");
  if (!(s.sample_time > 0.0) || !std::isfinite(s.sample_time)) throw InputError(where + ": sample_time must be > 0");
}

namespace {

// The selection's model: the chosen terms, their coefficients by least squares on the original (not
// orthogonalised) regressors (better conditioned than back-substituting the orthogonal ones).
NarxModel LeastSquaresModel(const NarxSpec& spec, const std::vector<NarxTerm>& candidates, const Regression& reg,
                            const std::vector<int>& chosen) {
  Eigen::MatrixXd a(reg.target.size(), static_cast<int>(chosen.size()));
  for (size_t k = 0; k < chosen.size(); ++k) a.col(static_cast<int>(k)) = reg.candidates.col(chosen[k]);
  const Eigen::VectorXd theta = a.colPivHouseholderQr().solve(reg.target);
  NarxModel m;
  m.orders = spec.orders;
  m.sample_time = spec.sample_time;
  for (size_t k = 0; k < chosen.size(); ++k) {
    m.terms.push_back(candidates[chosen[k]]);
    m.theta.push_back(theta(static_cast<int>(k)));
  }
  ValidateNarxModel(m, "NARX term selection");
  return m;
}

void Frols(const NarxSpec& spec, const std::vector<NarxTerm>& candidates, const Regression& reg, TermSelection& out,
           std::vector<int>& kept) {
  const int rows = static_cast<int>(reg.target.size());
  const double yy = reg.target.squaredNorm();
  // Modified Gram–Schmidt, kept current: w holds each candidate's part orthogonal to the chosen ones.
  Eigen::MatrixXd w = reg.candidates;
  const Eigen::VectorXd norms = reg.candidates.colwise().squaredNorm().transpose();
  std::vector<bool> chosen(candidates.size(), false);
  std::vector<int> order;
  double explained = 0.0;
  double best_criterion = std::numeric_limits<double>::infinity();
  int best_count = 0;
  for (int k = 0; k < spec.max_terms; ++k) {
    int pick = -1;
    double pick_err = -1.0;
    for (int j = 0; j < w.cols(); ++j) {
      if (chosen[j]) continue;
      const double ww = w.col(j).squaredNorm();
      if (ww <= kCollinear * norms(j) || ww <= 0.0) continue;
      const double wy = w.col(j).dot(reg.target);
      const double err = wy * wy / (ww * yy);
      if (err > pick_err) pick_err = err, pick = j;
    }
    if (pick < 0) break;  // every candidate left is collinear with the chosen ones
    chosen[pick] = true;
    order.push_back(pick);
    explained += pick_err;
    const Eigen::VectorXd q = w.col(pick);
    const double qq = q.squaredNorm();
    for (int j = 0; j < w.cols(); ++j) {
      if (!chosen[j]) w.col(j) -= (q.dot(w.col(j)) / qq) * q;
    }
    const double rss = std::max(0.0, 1.0 - explained) * yy;
    SelectedTerm st{candidates[pick], pick_err, Criterion(spec.criterion, rss, rows, k + 1),
                    std::numeric_limits<double>::quiet_NaN(), {}};
    out.steps.push_back(st);
    if (spec.criterion == TermCriterion::kErr) {
      best_count = k + 1;
      if (1.0 - explained < spec.err_tolerance) break;
    } else if (st.criterion < best_criterion) {
      best_criterion = st.criterion;
      best_count = k + 1;
    }
  }
  if (best_count == 0) throw InputError("NARX term selection: no candidate term is independent of the others");
  out.kept = best_count;
  kept.assign(order.begin(), order.begin() + best_count);
}

// Scores term sets by their free-run error: the one-step coefficients from the Gram matrix of the
// column-scaled candidates (a k × k solve per set), then a simulation of every record.
class FreeRunScorer final {
 public:
  FreeRunScorer(const NarxSpec& spec, const std::vector<NarxTerm>& candidates, const Regression& reg,
                const Experiments& u, const Experiments& y, int init, bool from_rest)
      : spec_(spec), candidates_(candidates), u_(u), y_(y), init_(init), from_rest_(from_rest) {
    scale_ = reg.candidates.colwise().norm().transpose();
    for (int j = 0; j < scale_.size(); ++j) scale_(j) = scale_(j) > 0.0 ? scale_(j) : 1.0;
    const Eigen::MatrixXd scaled = reg.candidates * scale_.cwiseInverse().asDiagonal();
    gram_ = scaled.transpose() * scaled;
    moment_ = scaled.transpose() * reg.target;
  }

  /// Σ (y − ŷ)² over t ≥ init of every record; +inf when the set is rank deficient or diverges.
  double Cost(const std::vector<int>& set) const {
    const int k = static_cast<int>(set.size());
    Eigen::MatrixXd g(k, k);
    Eigen::VectorXd b(k);
    for (int i = 0; i < k; ++i) {
      b(i) = moment_(set[i]);
      for (int j = 0; j < k; ++j) g(i, j) = gram_(set[i], set[j]);
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(g);
    // Unit-norm columns: a pivot this small is a candidate collinear with the others.
    qr.setThreshold(1e-12);
    if (qr.rank() < k) return std::numeric_limits<double>::infinity();
    const Eigen::VectorXd theta = qr.solve(b);
    NarxModel m;
    m.orders = spec_.orders;
    for (int i = 0; i < k; ++i) {
      m.terms.push_back(candidates_[set[i]]);
      m.theta.push_back(theta(i) / scale_(set[i]));
    }
    double cost = 0.0;
    for (size_t e = 0; e < u_.size(); ++e) {
      const int lag = m.orders.max_lag();
      const std::vector<double> state =
          from_rest_ ? std::vector<double>{} : std::vector<double>(y_[e].begin(), y_[e].begin() + lag);
      const std::vector<double> y_hat = Simulate(m, u_[e], state);
      for (size_t t = init_; t < y_hat.size(); ++t) cost += (y_[e][t] - y_hat[t]) * (y_[e][t] - y_hat[t]);
      if (!std::isfinite(cost)) return std::numeric_limits<double>::infinity();
    }
    return cost;
  }

 private:
  const NarxSpec& spec_;
  const std::vector<NarxTerm>& candidates_;
  const Experiments& u_;
  const Experiments& y_;
  int init_;
  bool from_rest_;
  Eigen::VectorXd scale_;
  Eigen::MatrixXd gram_;
  Eigen::VectorXd moment_;
};

// Simulation-error selection with pruning (SEMP).
void SelectBySimulation(const NarxSpec& spec, const std::vector<NarxTerm>& candidates, const FreeRunScorer& scorer,
                        int samples, TermSelection& out, std::vector<int>& kept) {
  std::vector<int> chosen;
  double cost = std::numeric_limits<double>::infinity();
  double best_criterion = std::numeric_limits<double>::infinity();
  // Additions are capped: a pruned term may come back, and each round must end.
  for (int round = 0; round < 3 * spec.max_terms && static_cast<int>(chosen.size()) < spec.max_terms; ++round) {
    int pick = -1;
    double pick_cost = std::numeric_limits<double>::infinity();
    for (int j = 0; j < static_cast<int>(candidates.size()); ++j) {
      if (std::find(chosen.begin(), chosen.end(), j) != chosen.end()) continue;
      std::vector<int> trial = chosen;
      trial.push_back(j);
      const double c = scorer.Cost(trial);
      if (c < pick_cost) pick_cost = c, pick = j;
    }
    if (pick < 0 || !(pick_cost < cost)) break;  // nothing simulates better than what is chosen
    const double previous = cost;
    chosen.push_back(pick);
    cost = pick_cost;
    SelectedTerm st{candidates[pick], std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, {}};
    // Pruning: drop the term whose removal lowers the free-run error most, while one does.
    for (bool pruned = true; pruned && chosen.size() > 1;) {
      pruned = false;
      int drop = -1;
      double drop_cost = cost;
      for (size_t i = 0; i + 1 < chosen.size(); ++i) {  // not the term just added
        std::vector<int> trial = chosen;
        trial.erase(trial.begin() + static_cast<long>(i));
        const double c = scorer.Cost(trial);
        if (c < drop_cost) drop_cost = c, drop = static_cast<int>(i);
      }
      if (drop >= 0) {
        st.pruned.push_back(candidates[chosen[drop]]);
        chosen.erase(chosen.begin() + drop);
        cost = drop_cost;
        pruned = true;
      }
    }
    st.free_run_cost = cost;
    st.criterion = Criterion(spec.criterion, cost, samples, static_cast<int>(chosen.size()));
    out.steps.push_back(st);
    if (spec.criterion == TermCriterion::kErr) {
      kept = chosen;
      if (std::isfinite(previous) && previous - cost < spec.err_tolerance * previous) break;
    } else if (st.criterion < best_criterion) {
      best_criterion = st.criterion;
      kept = chosen;
      out.kept = static_cast<int>(out.steps.size());
    }
  }
  if (kept.empty()) throw InputError("NARX term selection: no set of candidate terms simulates the data in free run");
  if (spec.criterion == TermCriterion::kErr) out.kept = static_cast<int>(out.steps.size());
}

}  // namespace

TermSelection SelectNarxTerms(const NarxSpec& spec, const Experiments& u, const Experiments& y, int init,
                              bool from_rest) {
  ValidateNarxSpec(spec, "NARX term selection");
  internal::ValidateData(u, y, init);
  const std::vector<NarxTerm> candidates = CandidateTerms(spec.orders, spec.degree);
  const Regression reg = BuildRegression(spec.orders, candidates, u, y, init);
  const int rows = static_cast<int>(reg.target.size());
  if (rows < 2 * spec.max_terms) {
    throw InputError("NARX term selection: " + std::to_string(rows) + " regression rows for up to " +
                     std::to_string(spec.max_terms) + " terms, expected at least twice as many rows");
  }
  TermSelection out;
  out.candidates = static_cast<int>(candidates.size());
  out.rows = rows;
  if (!(reg.target.squaredNorm() > 0.0)) throw InputError("NARX term selection: the output is zero throughout");
  std::vector<int> kept;
  if (spec.selection == TermSelectionMethod::kFrols) {
    Frols(spec, candidates, reg, out, kept);
  } else {
    int samples = 0;
    for (const auto& e : y) samples += static_cast<int>(e.size()) - init;
    SelectBySimulation(spec, candidates, FreeRunScorer(spec, candidates, reg, u, y, init, from_rest), samples, out, kept);
  }
  out.model = LeastSquaresModel(spec, candidates, reg, kept);
  return out;
}

namespace {

// The multi-start on the simulation error from `fit.selection.model`-like start `start`.
// Σ (y − ŷ)² of a model's free run over every record (from its first max_lag measured outputs
// with estimate_initial_state, else from rest); +inf when it diverges.
double FreeRunCost(const NarxModel& m, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  double cost = 0.0;
  for (size_t e = 0; e < u.size(); ++e) {
    const std::vector<double> state =
        options.estimate_initial_state ? std::vector<double>(y[e].begin(), y[e].begin() + InitialStateSize(m))
                                       : std::vector<double>{};
    const std::vector<double> y_hat = Simulate(m, u[e], state);
    for (size_t t = options.init_samples; t < y_hat.size(); ++t) cost += (y[e][t] - y_hat[t]) * (y[e][t] - y_hat[t]);
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

void Refine(const NarxModel& start, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options,
            NarxFit& fit) {
  // The start's own free-run cost, the reference the refinement must beat.
  fit.selection_free_run_cost = FreeRunCost(start, u, y, options);
  if (!std::isfinite(fit.selection_free_run_cost)) {
    throw InputError("NARX fit: the " + std::to_string(start.terms.size()) +
                     " terms of the start (the one-step-ahead fit) diverge in free run, so there is no start to "
                     "refine; lower the degree or max_terms, or use the stricter criterion (bic)");
  }
  internal::Parameterization param;
  param.AddPlain(NumParameters(start));
  internal::FullLayout layout;
  layout.AppendPlain(start.theta);
  // Every coefficient is free: named by its term.
  std::vector<std::string> names;
  for (const NarxTerm& term : start.terms) names.push_back(ToString(term, start.orders));
  static_cast<NonlinearFit<NarxModel>&>(fit) = internal::RunStarts(start, param, layout, u, y, options, names);
}

}  // namespace

NarxFit FitNarx(const NarxModel& initial, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  internal::ValidateData(u, y, options.init_samples);
  ValidateNarxModel(initial, "NARX fit: initial model");
  NarxFit fit;
  Refine(initial, u, y, options, fit);
  return fit;
}

NarxFit FitNarx(const NarxSpec& spec, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  NarxFit fit;
  fit.selection_method = spec.selection;
  fit.selection = SelectNarxTerms(spec, u, y, options.init_samples, !options.estimate_initial_state);
  // A one-step-ahead selection can keep terms that make the free run diverge. FROLS's models are
  // nested in the order it chose, so the largest one that simulates is taken instead (each with
  // its own least-squares coefficients); when none does, the fit fails (a result, not bad input).
  std::string shrunk;
  while (!std::isfinite(FreeRunCost(fit.selection.model, u, y, options)) && fit.selection.model.terms.size() > 1) {
    NarxSpec fewer = spec;
    fewer.max_terms = static_cast<int>(fit.selection.model.terms.size()) - 1;
    fewer.criterion = TermCriterion::kErr;  // keep them all: the largest simulable model is the point
    fewer.err_tolerance = 1e-300;
    const size_t before = fit.selection.model.terms.size();
    fit.selection = SelectNarxTerms(fewer, u, y, options.init_samples, !options.estimate_initial_state);
    shrunk = "; the " + std::to_string(before) + " selected terms diverged in free run, the first " +
             std::to_string(fit.selection.model.terms.size()) + " are kept";
  }
  if (!std::isfinite(FreeRunCost(fit.selection.model, u, y, options))) {
    static_cast<NonlinearFit<NarxModel>&>(fit).model = fit.selection.model;
    fit.status = SolverStatus::kFailed;
    fit.termination = "every nested model of the selection diverges in free run";
    fit.final_cost = std::numeric_limits<double>::infinity();
    fit.selection_free_run_cost = fit.final_cost;
    fit.fit_percent.assign(u.size(), std::numeric_limits<double>::quiet_NaN());
    return fit;
  }
  Refine(fit.selection.model, u, y, options, fit);
  fit.termination += shrunk;
  return fit;
}

}  // namespace derrick::identification
