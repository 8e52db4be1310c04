#pragma once

#include <string>

namespace derrick::solvers {

/// The outcome of a solver run, one vocabulary for the least-squares engine and the fits built on it
/// (DESIGN.md §5). A run that does not converge is a status, never an exception.
///
/// "converged" means the first-order optimality measure met its tolerance (see the solver's
/// summary for the measure and its value). Every other status says why the run stopped short:
/// - kIterationLimit: the iteration limit came first;
/// - kTimeLimit: the wall-time limit came first;
/// - kStalled: no further progress was possible or made (steps below the parameter tolerance,
///   a cost that no longer falls by the function tolerance, a trust region collapsed) while the
///   optimality measure was still above its tolerance: a slow creep is reported as this;
/// - kFailed: the solver could not run (the model could not be evaluated where it had to be).
enum class SolverStatus { kConverged, kIterationLimit, kTimeLimit, kStalled, kFailed };

std::string ToString(SolverStatus status);

}  // namespace derrick::solvers
