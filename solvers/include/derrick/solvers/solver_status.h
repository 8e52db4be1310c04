#pragma once

// How a solver run ended, in one vocabulary for every front door of derrick::solvers and
// derrick::identification (DESIGN.md §5): the least-squares engine (least_squares.h), the
// requirement tuner, the drilling optimiser, and the OE, Hammerstein–Wiener, Wiener–Hammerstein and
// ROP fits. Each front door's result derives from SolverOutcome, so that
//
//   const solvers::SolverOutcome& outcome = fit;           // any front door's result
//   if (outcome.status != solvers::SolverStatus::kConverged) std::cerr << outcome.OneLine() << "\n";
//
// reads alike everywhere, and a caller that only reports (an exit code, a progress line, a summary)
// needs nothing else. A run that does not converge is a status, never an exception: only malformed
// input throws (InputError), and a broken internal contract (InternalError, check.h).

#include <string>

namespace derrick::solvers {

/// Why a run stopped.
/// - kConverged: the front door's optimality test held at the returned point. For the bounded
///   least-squares problems that is the scaled projected gradient at most its tolerance (the engine's
///   optimality measure); for Ipopt, its overall KKT error (the scaled NLP error) at most `tol`
///   (Ipopt's Solve_Succeeded; "solved to an acceptable level" is not converged, see kStalled). A
///   solver without a first-order measure (NLopt's derivative-free methods, SLSQP as a cross-check)
///   converges on its own termination test (a step or objective change below its tolerance): the
///   front door's header says which, and `optimality` is then not measured (< 0).
/// - kIterationLimit: the iteration (or evaluation) budget came first;
/// - kTimeLimit: the wall-time (or CPU-time) limit came first;
/// - kStalled: no further progress was possible or made (steps below the parameter tolerance, a cost
///   that no longer falls by the function tolerance, a trust region collapsed, round-off, Ipopt's
///   acceptable level) while the optimality test did not hold: a slow creep is reported as this;
/// - kInfeasible: a constrained problem ended without a point that meets its constraints (the
///   requirement tuner: no evaluated point meets every requirement; the drilling optimiser: the limits
///   admit no feasible point, or the solver ended outside them). Not a proof that none exists,
///   except where the front door says so (crossed bounds);
/// - kFailed: the solver could not run (the model could not be evaluated where it had to be, or the
///   solver itself failed as software).
enum class SolverStatus { kConverged, kIterationLimit, kTimeLimit, kStalled, kInfeasible, kFailed };

/// "converged", "iteration limit", "time limit", "stalled", "infeasible", "failed": the words every
/// output (summary.json, report.md, stdout and stderr) uses.
std::string ToString(SolverStatus status);

/// The summary of a run that every front door's result carries (and derives from). Each front door
/// documents what its iterations and its cost are.
struct SolverOutcome {
  SolverStatus status = SolverStatus::kFailed;
  /// Why the run stopped, in words (the solver's own, with the measure and tolerance where it has
  /// them). Never the status itself: compare `status`, not this text.
  std::string termination;
  int iterations = 0;       ///< the solver's iterations (or evaluations, where the front door says so)
  double final_cost = 0.0;  ///< the objective at the returned point, in the front door's units
  /// The optimality measure that kConverged requires, at the returned point, and its tolerance
  /// (optimality < 0: not measured by this solver).
  double optimality = -1.0, optimality_tolerance = 0.0;

  bool converged() const { return status == SolverStatus::kConverged; }
  /// "<status> after <n> iterations, cost <final_cost>: <termination>", 4 significant digits.
  std::string OneLine() const;
};

}  // namespace derrick::solvers
