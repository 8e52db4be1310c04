#pragma once

// What a job leaves when it is stopped: nothing. SIGINT, SIGTERM and SIGHUP are taken by one
// thread (sigwait), which kills the gnuplot renders still running, removes every staging folder
// of this process, says so on stderr and then dies of the same signal (so a shell sees "killed by
// SIGINT", exit status 130). Without this a stopped job left `<out>.partial-<pid>-0` (issue 13,
// item 3). SIGKILL cannot be caught: the next run into the same place removes what a dead process
// left (RemoveStaleSiblings).

#include <spawn.h>
#include <sys/types.h>

#include <filesystem>

namespace derrick::app {

/// Blocks the three signals in the calling thread and starts the thread that waits for them. Call
/// it first in main(), before any other thread exists, so that every thread inherits the mask.
/// Without it (the tests) nothing is caught and the registrations below only cost a lock.
void InstallInterruptCleanup();

/// Whether a stop says "derrick: stopped by <signal>; nothing written" (default yes). An MPI
/// rank other than 0 does not: the launcher passes one stop to every rank, and rank 0 says it.
void SayStops(bool say);

/// A folder to remove, and a child process to end with `signal`, if the process is stopped
/// (<signal.h> is not included here: it defines macros such as si_value):
/// SIGKILL for a renderer, SIGTERM for a launcher that must stop its own processes first (mpirun).
void RegisterForCleanup(const std::filesystem::path& folder);
void UnregisterForCleanup(const std::filesystem::path& folder);
void RegisterChildForCleanup(pid_t pid);  // SIGKILL
void RegisterChildForCleanup(pid_t pid, int signal);
/// Starts argv[0] (SpawnWithDefaultSignals, support/child_process.h) and registers it with
/// `signal` in one step, so that a stop arriving in between cannot miss the child. A child
/// registered with another signal than SIGKILL (a launcher that stops processes of its own) is
/// waited for, up to 10 s, before this process dies; then it is killed.
/// Returns 0 and sets *pid, or the error number of the spawn.
int SpawnChildForCleanup(char* const argv[], const posix_spawn_file_actions_t* actions, int signal, pid_t* pid);
void UnregisterChildForCleanup(pid_t pid);

/// Removes what dead derrick processes left next to `final_dir`: `<name>.partial-<pid>-<n>` and
/// `<name>.old-<pid>-<n>` folders whose pid is not a running process and which hold derrick's
/// marker file (or nothing). A live process's folders, and anything else, are left alone.
void RemoveStaleSiblings(const std::filesystem::path& final_dir, const char* marker_file_name);

}  // namespace derrick::app
