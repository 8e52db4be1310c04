#include "derrick/identification/narx_order_selection.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>

#include "derrick/input_error.h"
#include "derrick/solvers/solver_status.h"

namespace derrick::identification {

NarxOrderSelection SelectNarxOrder(const NarxSpec& spec, const std::vector<int>& lags,
                                   const std::vector<std::vector<double>>& u_experiments,
                                   const std::vector<std::vector<double>>& y_experiments,
                                   const NonlinearFitOptions& options) {
  return SelectNarxOrder(spec, lags, RecordsOf(u_experiments, y_experiments), options);
}

NarxOrderSelection SelectNarxOrder(const NarxSpec& spec, const std::vector<int>& lags, const std::vector<MimoRecord>& records,
                                   const NonlinearFitOptions& options) {
  if (lags.empty()) throw InputError("NARX order selection: no lag to choose from");
  for (int lag : lags) {
    if (lag < 1) throw InputError("NARX order selection: every lag must be >= 1, got " + std::to_string(lag));
  }
  // N: every fitted residual, each output's samples after init_samples in every record.
  double samples = 0.0;
  for (const MimoRecord& r : records) {
    samples += (static_cast<double>(r.samples()) - options.init_samples) * static_cast<double>(r.y.size());
  }
  NarxOrderSelection out;
  std::exception_ptr first_failure;
  double best = std::numeric_limits<double>::infinity();
  for (int lag : lags) {
    NarxSpec s = spec;
    s.orders.ny = s.orders.nu = lag;  // every channel pair's (per-pair lag matrices give way; delays stay)
    s.orders.output_lags.clear();
    s.orders.input_lags.clear();
    // A short lag has fewer candidate terms than the spec's cap allows.
    for (int j = 0; j < s.orders.outputs; ++j) {
      s.max_terms = std::min(s.max_terms, static_cast<int>(CandidateTerms(s.orders, s.degree, j).size()));
    }
    NarxOrderCandidate c;
    c.lag = lag;
    try {
      NarxFit fit = FitNarx(s, records, options);
      c.terms = static_cast<int>(fit.model.terms.size());
      c.parameters = c.terms + (options.estimate_initial_state
                                    ? static_cast<int>(records.size()) * InitialStateSize(fit.model)
                                    : 0);
      c.cost = fit.final_cost;
      c.status = std::string(solvers::ToString(fit.status));
      c.bic = samples * std::log(std::max(c.cost, 1e-300) / samples) + c.parameters * std::log(samples);
      if (!std::isfinite(c.cost) || fit.status == solvers::SolverStatus::kFailed) {
        c.bic = std::numeric_limits<double>::infinity();
      }
      // Nothing kept yet: keep even a failed fit (a result to report) until a candidate succeeds.
      const bool better = c.bic < best, first = out.chosen_lag == 0;
      if (better || first) {
        if (better) best = c.bic;
        out.fit = std::move(fit);
        out.chosen_lag = lag;
      }
    } catch (const InputError& e) {
      if (!first_failure) first_failure = std::current_exception();
      c.cost = c.bic = std::numeric_limits<double>::infinity();
      c.status = std::string("failed: ") + e.what();
    }
    out.candidates.push_back(c);
  }
  if (out.chosen_lag == 0) std::rethrow_exception(first_failure);  // every candidate threw
  return out;
}

}  // namespace derrick::identification
