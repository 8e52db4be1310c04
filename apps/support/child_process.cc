#include "support/child_process.h"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>

extern char** environ;

namespace derrick::app {

int SpawnWithDefaultSignals(char* const argv[], const posix_spawn_file_actions_t* actions, pid_t* pid) {
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK);
  const int error = posix_spawnp(pid, argv[0], actions, &attributes, argv, environ);
  posix_spawnattr_destroy(&attributes);
  return error;
}

int WaitForChild(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return status;
}

}  // namespace derrick::app
