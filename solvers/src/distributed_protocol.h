#pragma once

// Internal to derrick::solvers: the messages of a distributed solve (derrick/solvers/distributed.h).
//
//   rank 0 → r   kTagBlock        one block to evaluate: block, with_jacobian, z
//   r → rank 0   kTagBlockResult  block, ok, its residuals (√w applied) and, asked for, its Jacobian
//   rank 0 → all kTagSolveEnd     the LeastSquaresResult: the solve is over, every rank returns it
//   rank 0 → all kTagSolveError   the solve threw on rank 0: kind and message, thrown again there
//   rank 0 → r   kTagItem         ForEachItem: one item's index
//   r → rank 0   kTagItemResult   the item's index and result
//   rank 0 → all kTagItemsEnd     every item's result, in item order
//   r → rank 0   kTagGather       GatherToRoot: this rank's bytes
//
// The sweep's own messages (apps/job/sweep.cc) use tags below 100; a solve and a sweep never run at
// once on one launch.

#include <string>

#include "derrick/solvers/distributed.h"
#include "derrick/solvers/least_squares.h"

namespace derrick::solvers::distributed {

enum Tag : int {
  kTagBlock = 101,
  kTagBlockResult = 102,
  kTagSolveEnd = 103,
  kTagSolveError = 104,
  kTagItem = 105,
  kTagItemResult = 106,
  kTagItemsEnd = 107,
  kTagGather = 108,
};

/// Counted sends and receives through the installed transport. Receive waits for a message,
/// polling with a sleep that backs off from 5 µs to 500 µs. Each wake-up of a waiting thread
/// preempts an evaluating one where the ranks share the cores: with 50 µs a 16-block solve on 2
/// ranks of 2 cores took 1.16 s, with 500 µs or 1 ms 1.03 s, with 4 ms (the latency) 1.27 s.
void Send(int destination, int tag, const std::string& bytes);
Transport::Message Receive();
std::optional<Transport::Message> TryReceive();
void CountEvaluation();

/// A rank other than 0 in a distributed solve: evaluates the blocks rank 0 sends until the solve
/// ends, and returns its result (or throws what rank 0's solve threw).
LeastSquaresResult ServeSolve(const LeastSquaresProblem& problem, const LeastSquaresOptions& options);

/// Rank 0: runs `solve`, then sends its result, or the exception it threw, to every other rank.
LeastSquaresResult LeadSolve(const std::function<LeastSquaresResult()>& solve);

}  // namespace derrick::solvers::distributed
