#pragma once

// The multi-start of the block-oriented fits (nonlinear_fit.h): Levenberg–Marquardt on simulation
// error from a start and from seeded perturbations of it, each experiment one residual block, the
// best stable end the result. FitHammersteinWiener and FitWienerHammerstein build the start, its
// Parameterization and its FullLayout, and hand them here.

#include <string>
#include <vector>

#include "block_parameterization.h"
#include "derrick/identification/mimo_record.h"
#include "derrick/identification/nonlinear_fit.h"
#include "nonlinear_fit_start.h"
#include "parameter_layout.h"

namespace derrick::identification::internal {

/// Multi-start LM from `start` (a model in the gauge `param` assumes; its parameters define start 0),
/// over the free parameters of `param` and, with estimate_initial_state, each experiment's initial
/// state. `param` and the residuals point into `start` (its nonlinearities): both must outlive the
/// call, which returns copies. Starts 1 … starts−1 perturb start 0 (Parameterization::Perturb, seeded
/// by (seed, start)), run on up to options.threads threads at once, and the lowest final cost among
/// the stable ends wins (ties: the lower start). Throws InputError when start 0 cannot be simulated.
/// Instantiated for HammersteinWienerModel and WienerHammersteinModel.
/// `names`: the free parameters' names for the uncertainty (empty: "p0", "p1", …).
///
/// Each record is one residual block of all the model's outputs, sample by sample
/// (r[(t − init)·outputs + j]); the block-oriented models have one output and one input, a NARX
/// model as many as its orders say. The single-channel form takes experiments (u[e], y[e]).
template <class Model>
NonlinearFit<Model> RunStarts(const Model& start, const Parameterization& param, const FullLayout& layout,
                              const std::vector<MimoRecord>& records, const NonlinearFitOptions& options,
                              const std::vector<std::string>& names = {});
template <class Model>
NonlinearFit<Model> RunStarts(const Model& start, const Parameterization& param, const FullLayout& layout,
                              const Experiments& u, const Experiments& y, const NonlinearFitOptions& options,
                              const std::vector<std::string>& names = {}) {
  return RunStarts(start, param, layout, RecordsOf(u, y), options, names);
}

}  // namespace derrick::identification::internal
