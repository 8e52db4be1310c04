#pragma once

// The MPI transport of derrick::solvers' distributed least squares (solvers/distributed.h), on the
// cluster's messages (cluster.h). Installed in main() under a launch of more than one rank.

namespace derrick::cluster {

/// Installs the transport for the rest of the process (no-op on one rank).
void InstallSolverTransport();

}  // namespace derrick::cluster
