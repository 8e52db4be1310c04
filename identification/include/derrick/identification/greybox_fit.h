#pragma once

// Grey-box identification: the free parameters of a physical model (greybox_model.h) fitted to
// measured records on simulation error, as MATLAB's nlgreyest does, with the project's bounded
// least-squares engine and exact derivatives through the simulation (Jets):
//
//   min over p, x0_r   Σ_r Σ_j Σ_{k ≥ skip} (w_j·(y_j,r(k) − ŷ_j,r(k; p, x0_r)))²,   lower ≤ p ≤ upper,
//
// ŷ the model's free run on record r's measured inputs (RK4, `substeps` steps per sample, the
// inputs linear between samples), from the initial state x0_r, which is the record's (taken from
// the data) or fitted per record. Several records (experiments, or windows of one) are fitted at
// once; several outputs each have a weight w_j (1/noise level; by default 1/std of the measured
// output, so each output counts in its own relative terms). Multi-start: the start and
// `starts − 1` points drawn log-uniformly (uniformly where a bound is ≤ 0) in the bounds, the best
// end point kept. At the optimum: the parameter covariance, standard deviations, 95 % intervals,
// correlations and the identifiability warnings (parameter_uncertainty.h).

#include <cstdint>
#include <string>
#include <vector>

#include "derrick/identification/greybox_model.h"
#include "derrick/identification/parameter_uncertainty.h"
#include "derrick/solvers/bounded_parameter.h"
#include "derrick/solvers/solver_status.h"

namespace derrick::identification {

/// One record: the model's inputs and the measured outputs at a uniform sample time.
struct GreyBoxRecord {
  std::string name;
  double sample_time = 0;                        ///< s
  std::vector<std::vector<double>> inputs;       ///< [input][sample], the model's input order, SI
  std::vector<std::vector<double>> outputs;      ///< [output][sample], SI; an empty vector: not measured
  std::vector<double> initial_state;             ///< per state, SI; NaN where the fit estimates it
  int samples() const { return inputs.empty() ? 0 : static_cast<int>(inputs[0].size()); }
};

struct GreyBoxFitSpec {
  /// One per model parameter, in the signature's order: start, bounds, scale (BoundedParameter).
  std::vector<solvers::BoundedParameter> parameters;
  std::vector<bool> free;               ///< per parameter; fixed ones keep their `initial`
  std::vector<double> output_weights;   ///< per output, 1/SI; ≤ 0: from the data (1/std); NaN: unused
  /// Per state: the bounds and scale of a fitted initial state (a record whose initial_state is NaN there).
  std::vector<solvers::BoundedParameter> initial_state_bounds;
  int substeps = 1;         ///< RK4 steps per sample
  int skip = 0;             ///< samples of each record left out of the cost (the transient of x0)
  int starts = 1;           ///< multi-start: the start and starts − 1 random points
  std::uint64_t seed = 1;   ///< of the random starts
  int max_iterations = 100;
  int threads = 1;
};

struct GreyBoxStart {
  std::vector<double> start;  ///< the free parameters it started from
  double final_cost = 0;
  std::string status;
};

struct GreyBoxFit : solvers::SolverOutcome {
  std::vector<double> parameters;                   ///< every model parameter, signature order, SI
  std::vector<std::vector<double>> initial_states;  ///< per record, every state
  ParameterUncertainty uncertainty;                 ///< of the free parameters (and fitted states)
  std::vector<GreyBoxStart> starts;
  std::vector<double> output_weights;               ///< as used, per output
  double initial_cost = 0;                          ///< at the best start
  double wall_s = 0;
};

/// The model's free run on a record: [output][sample] (the output at each sample time, the state
/// at k = 0 being x0). Throws DivergenceError when a state stops being finite, InputError for a
/// record that does not fit the model.
std::vector<std::vector<double>> SimulateGreyBox(const GreyBoxModel& model, const std::vector<double>& parameters,
                                                 const GreyBoxRecord& record, const std::vector<double>& x0,
                                                 int substeps);

/// Monte Carlo (parametric bootstrap) intervals, for where the linearised ones are not to be
/// trusted (a parameter near a bound, a strongly nonlinear model): `runs` synthetic data sets, each
/// the fit's free run plus Gaussian noise of the fit's residual level (σ_j = s/w_j per output), are
/// refitted from the fit's end point; the percentiles of the estimates are the intervals.
struct MonteCarloIntervals {
  std::vector<std::string> names;               ///< as ParameterUncertainty's (free parameters, fitted states)
  std::vector<double> mean, standard_deviation, lower95, upper95;  ///< 2.5 and 97.5 percentiles
  int runs = 0, failed = 0;                     ///< refits, and those that did not end in a usable point
};

MonteCarloIntervals GreyBoxMonteCarlo(const GreyBoxModel& model, const std::vector<GreyBoxRecord>& records,
                                      const GreyBoxFitSpec& spec, const GreyBoxFit& fit, int runs,
                                      std::uint64_t seed);

/// The sensitivities of the free run to the parameters, by Jets through the simulation:
/// [output][sample][parameter] = ∂ŷ_j(k)/∂p_i (x0 held fixed).
std::vector<std::vector<std::vector<double>>> GreyBoxSensitivities(const GreyBoxModel& model,
                                                                   const std::vector<double>& parameters,
                                                                   const GreyBoxRecord& record,
                                                                   const std::vector<double>& x0, int substeps);

/// Fits the free parameters (and the initial states the records leave NaN). Throws InputError for
/// inconsistent sizes, bounds, or a start at which a record cannot be simulated.
GreyBoxFit FitGreyBox(const GreyBoxModel& model, const std::vector<GreyBoxRecord>& records,
                      const GreyBoxFitSpec& spec);

}  // namespace derrick::identification
