#pragma once

// Under mpirun a tune job's scenarios are simulated on whichever rank evaluated them
// (solvers/distributed.h), so the responses the solver recorded at the start and at the end
// (ResponseMemo) are spread over the ranks. Rank 0 collects them here, so its outputs reuse the
// very simulations a one-process run reuses: the same numbers, bit for bit, for any number of
// ranks (a double simulation equals a Jet pass's values only to round-off).

#include <memory>
#include <vector>

#include "derrick/solvers/closed_loop_residual.h"

namespace derrick::app {

/// Every rank calls it after the solve, with its memos (one per scenario) and the start's and the
/// end's values of each scenario's gain set. On rank 0 the responses it lacks are recorded into its
/// memos from the other ranks'. Nothing happens outside an MPI launch.
void GatherRecordedResponses(const std::vector<std::shared_ptr<solvers::ResponseMemo>>& memos,
                             const std::vector<std::vector<double>>& start, const std::vector<std::vector<double>>& end);

}  // namespace derrick::app
