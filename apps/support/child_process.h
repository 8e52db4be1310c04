#pragma once

// Starting a child program from derrick. derrick blocks SIGINT, SIGTERM and SIGHUP in every thread
// for its cleanup thread (interrupt_cleanup.h), and a child inherits the mask through exec: a
// renderer or a launcher started with it could not be interrupted. Every child starts here, with
// no signal blocked.

#include <spawn.h>
#include <sys/types.h>

namespace derrick::app {

/// posix_spawnp of argv[0] (looked up on PATH) with `actions` (may be null) and an empty signal
/// mask. Returns 0 and sets *pid, or the error number (ENOENT: not found on PATH).
int SpawnWithDefaultSignals(char* const argv[], const posix_spawn_file_actions_t* actions, pid_t* pid);

/// waitpid(pid) until the child has ended (EINTR retried); the raw status, or -1 if it cannot be waited for.
int WaitForChild(pid_t pid);

}  // namespace derrick::app
