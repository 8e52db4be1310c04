#include "cluster/launch.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <system_error>

#include "cluster/cluster.h"
#include "derrick/input_error.h"
#include "support/child_process.h"
#include "support/interrupt_cleanup.h"

namespace derrick::cluster {
namespace {
namespace fs = std::filesystem;

bool OnPath(const std::string& program) {
  std::string dirs;
  if (const char* path = std::getenv("PATH")) {
    dirs = path;
  } else {
    // No PATH: posix_spawnp searches the system's default, and so does this.
    dirs.resize(::confstr(_CS_PATH, nullptr, 0));
    if (!dirs.empty()) ::confstr(_CS_PATH, dirs.data(), dirs.size());
    while (!dirs.empty() && dirs.back() == '\0') dirs.pop_back();
  }
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(end > start ? dirs.substr(start, end - start) : ".") / program;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return true;
    start = end + 1;
  }
  return false;
}

// Set by OpenMPI, PMIx (srun, newer mpiruns) and the MPICH family in every rank they start.
bool InsideALaunch() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name)) return true;
  }
  return false;
}

std::string ChooseLauncher(const std::string& asked) {
  if (asked == "mpirun" || asked == "srun") {
    if (!OnPath(asked)) {
      throw InputError("launch: --launcher " + asked + ": '" + asked + "' is not on PATH" +
                       (asked == "mpirun" ? " (Debian: the openmpi-bin package, which ./derrick installs)" : ""));
    }
    return asked;
  }
  if (asked != "auto") throw InputError("launch: --launcher '" + asked + "': expected auto, mpirun or srun");
  // Inside a Slurm allocation srun places the ranks on the allocated nodes; elsewhere mpirun.
  if (std::getenv("SLURM_JOB_ID") && OnPath("srun")) return "srun";
  if (OnPath("mpirun")) return "mpirun";
  throw InputError("launch: no MPI launcher on PATH (neither srun in a Slurm allocation nor mpirun; Debian: "
                   "the openmpi-bin package, which ./derrick installs)");
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  for (const std::string& x : v) {
    if (x == s) return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> LaunchCommandLine(const LaunchRequest& request, const std::string& program) {
  if (!Available()) {
    throw InputError("launch: this derrick was built without MPI (CMake found no MPI; Debian: libopenmpi-dev)");
  }
  if (InsideALaunch()) {
    throw InputError("launch: already running under an MPI launcher; run `derrick launch` from a shell, or the "
                     "subcommand itself under mpirun/srun");
  }
  if (request.ranks < 1) throw InputError("launch: --ranks " + std::to_string(request.ranks) + ": expected at least 1");
  if (request.command.empty()) {
    throw InputError("launch: no subcommand to run, e.g. derrick launch --ranks 4 tune job.toml");
  }
  if (request.command.front() == "launch") throw InputError("launch: a launch cannot launch another launch");
  const std::string launcher = ChooseLauncher(request.launcher);
  std::vector<std::string> line{launcher, "-n", std::to_string(request.ranks)};
  // OpenMPI refuses to start as root unless told (a container, a CI runner); srun has no such rule.
  if (launcher == "mpirun" && ::geteuid() == 0 && !Contains(request.launcher_options, "--allow-run-as-root")) {
    line.push_back("--allow-run-as-root");
  }
  line.insert(line.end(), request.launcher_options.begin(), request.launcher_options.end());
  line.push_back(program);
  line.insert(line.end(), request.command.begin(), request.command.end());
  return line;
}

LaunchOutcome InterpretLaunchStatus(int wait_status, const std::string& launcher) {
  const std::string ended = "; the whole run was ended and nothing was written";
  if (wait_status < 0) return {1, "derrick launch: cannot wait for " + launcher + ended};
  if (WIFSIGNALED(wait_status)) {
    const int s = WTERMSIG(wait_status);
    return {1, "derrick launch: " + launcher + " itself was ended by signal " + std::to_string(s) + " (" +
                   ::strsignal(s) + ")" + ended};
  }
  const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : 1;
  if (code == 0) return {0, ""};
  // Every rank reads the same job and refuses it with the same located message (exit 2): the
  // launcher passes the lowest rank's code on.
  if (code == 2) return {2, ""};
  if (code == 1) return {1, "derrick launch: the job failed on a rank, or " + launcher + " could not start it (its message is above)" + ended};
  // OpenMPI and Slurm report a rank that died of a signal as 128 + the signal. OpenMPI's mpirun
  // also exits in that range for failures of its own (132 when it cannot run the program, 135 for
  // a working directory that does not exist), which its message above then names.
  if (code > 128 && code < 128 + NSIG) {
    const int s = code - 128;
    const std::string own = launcher == "mpirun" ? ", or mpirun could not start the ranks (its message is above)" : "";
    return {1, "derrick launch: a rank died of signal " + std::to_string(s) + " (" + ::strsignal(s) + ")" + own + ended};
  }
  return {1, "derrick launch: " + launcher + " ended with code " + std::to_string(code) + ended};
}

int RunLaunch(const LaunchRequest& request) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("launch: cannot find this program's own path (/proc/self/exe): " + ec.message());
  const std::vector<std::string> line = LaunchCommandLine(request, self.string());
  std::vector<char*> argv;
  std::vector<std::string> storage = line;
  for (std::string& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  // Stopped (Ctrl-C, SIGTERM from a batch system): the launcher gets SIGTERM, which it forwards to
  // the ranks, whose cleanup removes their staging folders (SIGKILL would leave them running), and
  // this process waits for it before it dies.
  pid_t pid = 0;
  if (const int error = app::SpawnChildForCleanup(argv.data(), nullptr, SIGTERM, &pid); error != 0) {
    throw std::runtime_error("launch: cannot start " + line.front() + ": " + std::strerror(error));
  }
  // Seen ended but not reaped before it is unregistered: its pid cannot be reused by another
  // process that a stop would then signal.
  siginfo_t info{};
  while (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOWAIT) < 0 && errno == EINTR) {
  }
  app::UnregisterChildForCleanup(pid);
  const int status = app::WaitForChild(pid);
  const LaunchOutcome outcome = InterpretLaunchStatus(status, line.front());
  if (!outcome.message.empty()) std::cerr << outcome.message << "\n";
  return outcome.exit_code;
}

}  // namespace derrick::cluster
