#pragma once

// The one Ipopt setup of derrick's solvers (the requirement tuner's and the drilling optimiser's).
// Two setups had drifted apart: one called Initialize(), which reads an ipopt.opt from the working
// directory, so a stray file there changed the drilling optimum (issue 14).

#include <mutex>
#include <string>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>

namespace derrick::solvers {

/// Held for the whole life of an IpoptApplication, from before MakeIpoptApplication to after the
/// application is released: Debian's Ipopt solves its linear systems with the sequential MUMPS,
/// whose Fortran state is global, so two solves on two threads (a sweep's cases side by side)
/// crashed in it ("DEALLOCATE unallocated", segfaults, MPI_ABORT) about two runs in three. Solves
/// therefore run one at a time in a process; the simulations inside one solve still use its threads.
[[nodiscard]] std::unique_lock<std::mutex> LockIpopt();

/// An initialised IpoptApplication that prints nothing (no banner, print_level 0) and reads no
/// options file. Callers set their own options on it afterwards. Throws std::runtime_error if Ipopt
/// cannot initialise.
Ipopt::SmartPtr<Ipopt::IpoptApplication> MakeIpoptApplication();

/// Ipopt's overall NLP error at its final iterate, or −1 where Ipopt ended before it had one to
/// measure (an invalid number at the start, an internal error, an option it refused): its
/// calculated quantities are not set up then, and asking for the error crashes inside Ipopt
/// (seen as a segfault in dasum for a rate of penetration that overflows at the start).
double FinalNlpError(Ipopt::SolverReturn status, Ipopt::IpoptCalculatedQuantities* cq);

/// Ipopt's return status in words ("solved", "iteration limit reached", ...).
std::string DescribeIpoptStatus(Ipopt::ApplicationReturnStatus status);

/// ", KKT error 3.2e-11 <= 1e-10" (or "> "): Ipopt's overall NLP error at its final iterate against
/// `tol`, the measure SolverStatus::kConverged stands for; "" when the error is not known (< 0).
std::string DescribeKktError(double error, double tol);

}  // namespace derrick::solvers
