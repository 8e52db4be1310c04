#pragma once

// A job run by every rank of an MPI launch (issue 19): tune, identify and fit-rop share their
// least-squares solves (derrick/solvers/distributed.h), so the ranks must walk through the same job
// code together. Rank 0 runs it as a one-process run would; the others run it quietly into a
// private folder that is removed afterwards (what they compute besides the shared solves is the
// same on each rank, so their outputs are thrown away) and only rank 0's output folder appears.

#include <string_view>

#include "job/run_options.h"
#include "job/sweep.h"

namespace derrick::cluster {

/// Whether a subcommand's job shares its solves over the ranks (else rank 0 runs it alone): tune
/// by least squares (not by requirements, whose NLopt/Ipopt solve is one process's), identify and
/// fit-rop.
bool SharesSolves(std::string_view subcommand, const app::JobFile& job);

/// Runs `job` on this rank as described above and returns rank 0's exit code. A failure on any
/// rank (an InputError, any exception) is printed with the rank and ends the whole launch with its
/// exit code (2 or 1): the other ranks would otherwise wait for messages that never come.
int RunOnEveryRank(const app::JobFile& job, const app::JobRunner& run, const app::RunOptions& options);

}  // namespace derrick::cluster
