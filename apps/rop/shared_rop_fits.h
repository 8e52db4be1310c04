#pragma once

// fit-rop's fits, one per (depth window, model), all at once before the outputs are built: each is
// independent of the others, so they run on the job's threads and, under mpirun, on every rank
// (solvers/distributed.h ForEachItem), and every rank gets every result, exactly as one process
// computes it.

#include <vector>

#include "derrick/identification/rop_fit.h"

namespace derrick::app {

struct RopFitTask {
  identification::RopModelKind kind = identification::RopModelKind::kBourgoyneYoung;
  const std::vector<identification::RopSample>* train = nullptr;  ///< not owned
  identification::RopFitOptions options;
};

struct SharedRopFit {
  identification::RopFitResult fit;
  double seconds = 0.0;  ///< the fit's wall time, where it ran
};

/// Every task's fit, in task order. `on_done` (may be empty) is called on the calling rank after
/// each of its own fits, under a lock, with the number done so far there.
std::vector<SharedRopFit> FitRopTasks(const std::vector<RopFitTask>& tasks, int threads,
                                      const std::function<void(int)>& on_done);

}  // namespace derrick::app
