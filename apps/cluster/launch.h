#pragma once

// `derrick launch`: derrick starts its own MPI launch (issue 19, item 5). Under a plain `mpirun`,
// a rank that dies of a signal (killed, out of memory, a node lost) makes mpirun exit with
// 128 + the signal, and nothing in the ranks can change that: the dead rank cannot speak, and
// mpirun ends the others. `derrick launch` runs mpirun (or srun inside a Slurm allocation) as its
// child and turns the launch's end into derrick's exit codes, with a message that says what
// happened:
//
//   0  every rank finished; rank 0 wrote the output folder
//   1  the job failed on a rank, or a rank died (a signal, or the launcher could not start it):
//      the whole run was ended and nothing was written
//   2  bad input (every rank reads the same job and refuses it with the same message)
//
// Output is all or nothing as in every run: rank 0 alone writes, at the end, atomically; mpirun
// stops the ranks that are still running with SIGTERM, on which each removes its staging folders.

#include <string>
#include <vector>

namespace derrick::cluster {

struct LaunchRequest {
  int ranks = 0;
  std::string launcher = "auto";              ///< auto | mpirun | srun
  std::vector<std::string> launcher_options;  ///< passed to the launcher before the program
  std::vector<std::string> command;           ///< the subcommand and its arguments
};

/// The launcher's command line: launcher, its options, this program, the command. InputError for a
/// request that cannot run (no MPI in this build, no launcher on PATH, ranks < 1, no command,
/// already inside a launch).
std::vector<std::string> LaunchCommandLine(const LaunchRequest& request, const std::string& program);

/// Runs the launch and waits for it; derrick's exit code for how it ended (above), after a message
/// on stderr for every end but 0.
int RunLaunch(const LaunchRequest& request);

/// The exit code and the message for a launcher's wait status (exposed for the tests).
struct LaunchOutcome {
  int exit_code = 0;
  std::string message;  ///< empty for exit code 0
};
LaunchOutcome InterpretLaunchStatus(int wait_status, const std::string& launcher);

}  // namespace derrick::cluster
