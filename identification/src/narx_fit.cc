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

// The regression rows of output j's equation in every record, t ≥ max(max_lag, init): the
// candidates' values (one column each, evaluated on the measured outputs) and the target y_j(t).
struct Regression {
  Eigen::MatrixXd candidates;
  Eigen::VectorXd target;
};

Regression BuildRegression(const NarxOrders& o, int j, const std::vector<NarxTerm>& terms,
                           const std::vector<MimoRecord>& records, int init) {
  const int first = std::max(o.max_lag(), init);
  int rows = 0;
  for (const MimoRecord& r : records) rows += std::max(0, r.samples() - first);
  Regression reg{Eigen::MatrixXd(rows, static_cast<int>(terms.size())), Eigen::VectorXd(rows)};
  double phi[kMaxNarxRegressors];
  int row = 0;
  for (const MimoRecord& r : records) {
    const auto y_of = [&](int c, int s) { return r.y[c][s]; };
    const auto u_of = [&](int i, int s) { return r.u[i][s]; };
    for (int t = first; t < r.samples(); ++t, ++row) {
      FillRegressors(o, j, y_of, u_of, t, phi);
      for (size_t k = 0; k < terms.size(); ++k) {
        double v = 1.0;
        for (int q : terms[k]) v *= phi[q];
        reg.candidates(row, static_cast<int>(k)) = v;
      }
      reg.target(row) = r.y[j][t];
    }
  }
  return reg;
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
  const bool several = s.orders.outputs > 1;
  for (int j = 0; j < s.orders.outputs; ++j) {
    const std::string of = several ? " for output " + std::to_string(j + 1) : std::string();
    const size_t candidates = CandidateTerms(s.orders, s.degree, j).size();
    if (candidates > static_cast<size_t>(kMaxCandidates)) {
      throw InputError(where + ": " + std::to_string(candidates) + " candidate terms" + of + " (" +
                       (several ? std::string("regressors ") : std::string("ny + nu = ")) +
                       std::to_string(s.orders.num_regressors(j)) + ", degree " + std::to_string(s.degree) + "), at most " +
                       std::to_string(kMaxCandidates) + ": lower the lags or the degree");
    }
    if (s.max_terms < 1 || s.max_terms > static_cast<int>(candidates)) {
      throw InputError(where + ": max_terms = " + std::to_string(s.max_terms) + ", expected 1.." + std::to_string(candidates) +
                       " (the candidate terms" + of + ")");
    }
  }
  if (!(s.err_tolerance > 0.0 && s.err_tolerance < 1.0)) throw InputError(where + ": err_tolerance must be in (0, 1)");
  if (!(s.sample_time > 0.0) || !std::isfinite(s.sample_time)) throw InputError(where + ": sample_time must be > 0");
  if (several && s.selection == TermSelectionMethod::kSimulationError) {
    // Scoring one equation's candidates by free run needs the other equations' terms, which are
    // being chosen at the same time: not done here.
    throw InputError(where + ": selection by simulation error takes a single-output model; select the terms of " +
                     std::to_string(s.orders.outputs) + " outputs by FROLS");
  }
}

namespace {

// One equation of the selection's model: the chosen terms, their coefficients by least squares on
// the original (not orthogonalised) regressors (better conditioned than back-substituting the
// orthogonal ones), appended to m.
void AppendLeastSquares(const std::vector<NarxTerm>& candidates, const Regression& reg, const std::vector<int>& chosen,
                        NarxModel& m) {
  Eigen::MatrixXd a(reg.target.size(), static_cast<int>(chosen.size()));
  for (size_t k = 0; k < chosen.size(); ++k) a.col(static_cast<int>(k)) = reg.candidates.col(chosen[k]);
  const Eigen::VectorXd theta = a.colPivHouseholderQr().solve(reg.target);
  for (size_t k = 0; k < chosen.size(); ++k) {
    m.terms.push_back(candidates[chosen[k]]);
    m.theta.push_back(theta(static_cast<int>(k)));
  }
}

// `max_terms`: this equation's cap (the spec's, or fewer when a selection that diverged is shrunk).
void Frols(const NarxSpec& spec, int max_terms, const std::vector<NarxTerm>& candidates, const Regression& reg,
           OutputTermSelection& out, std::vector<int>& kept) {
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
  for (int k = 0; k < max_terms; ++k) {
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
                const std::vector<MimoRecord>& records, int init, bool from_rest)
      : spec_(spec), candidates_(candidates), records_(records), init_(init), from_rest_(from_rest) {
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
    // One output (ValidateNarxSpec): its state is its first max_lag measured values.
    double cost = 0.0;
    for (const MimoRecord& r : records_) {
      const std::vector<double>& y = r.y[0];
      const int lag = m.orders.max_lag();
      const std::vector<double> state = from_rest_ ? std::vector<double>{} : std::vector<double>(y.begin(), y.begin() + lag);
      const std::vector<double> y_hat = Simulate(m, r, state)[0];
      for (size_t t = init_; t < y_hat.size(); ++t) cost += (y[t] - y_hat[t]) * (y[t] - y_hat[t]);
      if (!std::isfinite(cost)) return std::numeric_limits<double>::infinity();
    }
    return cost;
  }

 private:
  const NarxSpec& spec_;
  const std::vector<NarxTerm>& candidates_;
  const std::vector<MimoRecord>& records_;
  int init_;
  bool from_rest_;
  Eigen::VectorXd scale_;
  Eigen::MatrixXd gram_;
  Eigen::VectorXd moment_;
};

// Simulation-error selection with pruning (SEMP).
void SelectBySimulation(const NarxSpec& spec, const std::vector<NarxTerm>& candidates, const FreeRunScorer& scorer,
                        int samples, OutputTermSelection& out, std::vector<int>& kept) {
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

namespace {

// Term selection with a cap per output (max_terms[j]); the spec's own cap otherwise.
TermSelection SelectTerms(const NarxSpec& spec, const std::vector<int>& max_terms, const std::vector<MimoRecord>& records,
                          int init, bool from_rest) {
  ValidateNarxSpec(spec, "NARX term selection");
  ValidateMimoRecords(records, spec.orders.inputs, spec.orders.outputs, init, "NARX term selection");
  TermSelection out;
  out.model.orders = spec.orders;
  out.model.sample_time = spec.sample_time;
  const int outputs = spec.orders.outputs;
  const std::string where = "NARX term selection";
  for (int j = 0; j < outputs; ++j) {
    const std::string of = outputs > 1 ? " of output " + std::to_string(j + 1) : std::string();
    const std::vector<NarxTerm> candidates = CandidateTerms(spec.orders, spec.degree, j);
    const Regression reg = BuildRegression(spec.orders, j, candidates, records, init);
    const int rows = static_cast<int>(reg.target.size());
    if (rows < 2 * spec.max_terms) {
      throw InputError(where + ": " + std::to_string(rows) + " regression rows for up to " + std::to_string(spec.max_terms) +
                       " terms, expected at least twice as many rows");
    }
    OutputTermSelection sel;
    sel.candidates = static_cast<int>(candidates.size());
    sel.rows = rows;
    if (!(reg.target.squaredNorm() > 0.0)) throw InputError(where + ": the output" + of + " is zero throughout");
    std::vector<int> kept;
    if (spec.selection == TermSelectionMethod::kFrols) {
      Frols(spec, max_terms[j], candidates, reg, sel, kept);
    } else {
      int samples = 0;
      for (const MimoRecord& r : records) samples += r.samples() - init;
      SelectBySimulation(spec, candidates, FreeRunScorer(spec, candidates, reg, records, init, from_rest), samples, sel, kept);
    }
    AppendLeastSquares(candidates, reg, kept, out.model);
    if (outputs > 1) out.model.terms_per_output.push_back(static_cast<int>(kept.size()));
    if (j == 0) {
      static_cast<OutputTermSelection&>(out) = sel;
    } else {
      out.other_outputs.push_back(sel);
    }
  }
  ValidateNarxModel(out.model, where);
  return out;
}

}  // namespace

TermSelection SelectNarxTerms(const NarxSpec& spec, const std::vector<MimoRecord>& records, int init, bool from_rest) {
  return SelectTerms(spec, std::vector<int>(std::max(1, spec.orders.outputs), spec.max_terms), records, init, from_rest);
}

TermSelection SelectNarxTerms(const NarxSpec& spec, const Experiments& u, const Experiments& y, int init, bool from_rest) {
  internal::ValidateData(u, y, init);
  return SelectNarxTerms(spec, RecordsOf(u, y), init, from_rest);
}

namespace {

// A record's first max_lag measured outputs as a NARX model's initial state (t-major, as
// SimulateNarx reads it).
std::vector<double> MeasuredState(const NarxModel& m, const MimoRecord& r) {
  const int outputs = m.orders.outputs;
  std::vector<double> state(InitialStateSize(m));
  for (size_t k = 0; k < state.size(); ++k) state[k] = r.y[k % outputs][k / outputs];
  return state;
}

// Σ (y − ŷ)² of a model's free run over every record and output (from its first max_lag measured
// outputs with estimate_initial_state, else from rest); +inf when it diverges.
double FreeRunCost(const NarxModel& m, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options) {
  double cost = 0.0;
  for (const MimoRecord& r : records) {
    const std::vector<std::vector<double>> y_hat =
        Simulate(m, r, options.estimate_initial_state ? MeasuredState(m, r) : std::vector<double>{});
    for (size_t j = 0; j < y_hat.size(); ++j) {
      for (size_t t = options.init_samples; t < y_hat[j].size(); ++t) cost += (r.y[j][t] - y_hat[j][t]) * (r.y[j][t] - y_hat[j][t]);
    }
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

// The coefficients' names: the term, after its output's name with several outputs ("y1: y2(t-1)").
std::vector<std::string> TermNames(const NarxModel& m) {
  std::vector<std::string> names;
  for (int j = 0, i = 0; j < m.orders.outputs; ++j) {
    for (int k = 0; k < m.TermCount(j); ++k, ++i) {
      const std::string term = ToString(m.terms[i], m.orders, j);
      names.push_back(m.orders.outputs == 1 ? term : "y" + std::to_string(j + 1) + ": " + term);
    }
  }
  return names;
}

// The multi-start on the simulation error from `start`, every output's coefficients together.
void Refine(const NarxModel& start, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options,
            NarxFit& fit) {
  // The start's own free-run cost, the reference the refinement must beat.
  fit.selection_free_run_cost = FreeRunCost(start, records, options);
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
  static_cast<NonlinearFit<NarxModel>&>(fit) = internal::RunStarts(start, param, layout, records, options, TermNames(start));
}

void ValidateRecordsFor(const NarxOrders& o, const std::vector<MimoRecord>& records, int init) {
  ValidateMimoRecords(records, o.inputs, o.outputs, init, "NARX fit");
}

}  // namespace

NarxFit FitNarx(const NarxModel& initial, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  ValidateNarxModel(initial, "NARX fit: initial model");
  ValidateRecordsFor(initial.orders, records, options.init_samples);
  NarxFit fit;
  Refine(initial, records, options, fit);
  return fit;
}

NarxFit FitNarx(const NarxSpec& spec, const std::vector<MimoRecord>& records, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  NarxFit fit;
  fit.selection_method = spec.selection;
  const bool from_rest = !options.estimate_initial_state;
  fit.selection = SelectNarxTerms(spec, records, options.init_samples, from_rest);
  // A one-step-ahead selection can keep terms that make the free run diverge. FROLS's models are
  // nested in the order it chose, so the largest one that simulates is taken instead (each with
  // its own least-squares coefficients; with several outputs, the equation with the most terms
  // loses its last one at a time); when none does, the fit fails (a result, not bad input).
  std::string shrunk;
  const auto largest = [](const NarxModel& m) {
    int at = 0;
    for (int j = 1; j < m.orders.outputs; ++j) at = m.TermCount(j) > m.TermCount(at) ? j : at;
    return at;
  };
  while (!std::isfinite(FreeRunCost(fit.selection.model, records, options)) &&
         fit.selection.model.TermCount(largest(fit.selection.model)) > 1) {
    const NarxModel& m = fit.selection.model;
    std::vector<int> caps;
    for (int j = 0; j < m.orders.outputs; ++j) caps.push_back(m.TermCount(j));
    --caps[largest(m)];
    NarxSpec fewer = spec;
    fewer.max_terms = *std::max_element(caps.begin(), caps.end());
    fewer.criterion = TermCriterion::kErr;  // keep them all: the largest simulable model is the point
    fewer.err_tolerance = 1e-300;
    const size_t before = m.terms.size();
    fit.selection = SelectTerms(fewer, caps, records, options.init_samples, from_rest);
    shrunk = "; the " + std::to_string(before) + " selected terms diverged in free run, the first " +
             std::to_string(fit.selection.model.terms.size()) + " are kept";
  }
  if (!std::isfinite(FreeRunCost(fit.selection.model, records, options))) {
    static_cast<NonlinearFit<NarxModel>&>(fit).model = fit.selection.model;
    fit.status = SolverStatus::kFailed;
    fit.termination = "every nested model of the selection diverges in free run";
    fit.final_cost = std::numeric_limits<double>::infinity();
    fit.selection_free_run_cost = fit.final_cost;
    fit.fit_percent.assign(records.size(), std::numeric_limits<double>::quiet_NaN());
    fit.output_fit_percent.assign(records.size(),
                                  std::vector<double>(spec.orders.outputs, std::numeric_limits<double>::quiet_NaN()));
    return fit;
  }
  Refine(fit.selection.model, records, options, fit);
  fit.termination += shrunk;
  return fit;
}

NarxFit FitNarx(const NarxModel& initial, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  internal::ValidateData(u, y, options.init_samples);
  return FitNarx(initial, RecordsOf(u, y), options);
}

NarxFit FitNarx(const NarxSpec& spec, const Experiments& u, const Experiments& y, const NonlinearFitOptions& options) {
  ValidateNonlinearFitOptions(options);
  internal::ValidateData(u, y, options.init_samples);
  return FitNarx(spec, RecordsOf(u, y), options);
}

}  // namespace derrick::identification
