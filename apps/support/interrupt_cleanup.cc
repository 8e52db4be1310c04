#include "support/interrupt_cleanup.h"

#include <sys/wait.h>

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <map>
#include <set>
#include <string>
#include <system_error>
#include <thread>

#include "support/child_process.h"

namespace derrick::app {
namespace fs = std::filesystem;
namespace {

std::atomic<bool> say_stops{true};


struct Registry {
  std::mutex mutex;
  std::set<fs::path> folders;
  std::map<pid_t, int> children;  // and the signal that ends each
};

Registry& TheRegistry() {
  static Registry* registry = new Registry;  // Never destroyed: the signal thread may outlive main's statics.
  return *registry;
}

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

[[noreturn]] void CleanUpAndDie(int signal_number) {
  {
    Registry& r = TheRegistry();
    std::lock_guard lock(r.mutex);
    for (const auto& [pid, signal] : r.children) ::kill(pid, signal);
    // A launcher (mpirun) stops its ranks on SIGTERM, and they remove their own staging folders:
    // give it the time to, so that whoever stopped this process does not go on while they run.
    for (const auto& [pid, signal] : r.children) {
      if (signal == SIGKILL) continue;
      bool ended = false;
      for (int i = 0; i < 1000 && !ended; ++i) {  // 10 s in steps of 10 ms
        int status = 0;
        const pid_t w = ::waitpid(pid, &status, WNOHANG);
        ended = w == pid || (w < 0 && errno != EINTR);  // reaped here, or by the thread that waits for it
        if (!ended) ::usleep(10000);
      }
      if (!ended) ::kill(pid, SIGKILL);
    }
    // The job's other threads run on while this one cleans up: one may write a file into a folder
    // between remove_all's listing and its rmdir, which then fails. Tried again until it is gone
    // (a stop under AddressSanitizer's timing once left an entry behind; this race is the likely
    // cause, not a proven one).
    for (const fs::path& folder : r.folders) {
      for (int attempt = 0; attempt < 50; ++attempt) {
        std::error_code ignored;
        fs::remove_all(folder, ignored);
        if (!fs::exists(folder, ignored)) break;
        ::usleep(2000);
      }
    }
  }
  if (say_stops.load()) {
    std::fprintf(stderr, "derrick: stopped by %s; nothing written\n", ::strsignal(signal_number));
    std::fflush(stderr);
  }
  // Die of the signal itself, as a process without the handler would.
  ::signal(signal_number, SIG_DFL);
  sigset_t set = StopSignals();
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  ::raise(signal_number);
  ::_exit(128 + signal_number);
}

}  // namespace

void SayStops(bool say) { say_stops = say; }

void InstallInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = StopSignals();
    ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int signal_number = 0;
      while (::sigwait(&set, &signal_number) != 0) {
      }
      CleanUpAndDie(signal_number);
    }).detach();
  });
}

void RegisterForCleanup(const fs::path& folder) {
  Registry& r = TheRegistry();
  std::lock_guard lock(r.mutex);
  r.folders.insert(folder);
}

void UnregisterForCleanup(const fs::path& folder) {
  Registry& r = TheRegistry();
  std::lock_guard lock(r.mutex);
  r.folders.erase(folder);
}

void RegisterChildForCleanup(pid_t pid, int signal) {
  Registry& r = TheRegistry();
  std::lock_guard lock(r.mutex);
  r.children[pid] = signal;
}

void RegisterChildForCleanup(pid_t pid) { RegisterChildForCleanup(pid, SIGKILL); }

int SpawnChildForCleanup(char* const argv[], const posix_spawn_file_actions_t* actions, int signal, pid_t* pid) {
  Registry& r = TheRegistry();
  std::lock_guard lock(r.mutex);  // CleanUpAndDie takes it first: the child is registered, or not yet started
  const int error = SpawnWithDefaultSignals(argv, actions, pid);
  if (error == 0) r.children[*pid] = signal;
  return error;
}

void UnregisterChildForCleanup(pid_t pid) {
  Registry& r = TheRegistry();
  std::lock_guard lock(r.mutex);
  r.children.erase(pid);
}

void RemoveStaleSiblings(const fs::path& final_dir, const char* marker_file_name) {
  std::error_code ec;
  const std::string name = final_dir.filename().string();
  for (const auto& entry : fs::directory_iterator(final_dir.parent_path(), ec)) {
    const std::string sibling = entry.path().filename().string();
    for (const char* tag : {".partial-", ".old-"}) {
      const std::string prefix = name + tag;
      if (sibling.rfind(prefix, 0) != 0) continue;
      // <prefix><pid>-<n>
      const std::string rest = sibling.substr(prefix.size());
      const size_t dash = rest.find('-');
      if (dash == std::string::npos || dash == 0) continue;
      if (rest.find_first_not_of("0123456789-") != std::string::npos) continue;
      const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
      if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
      if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
      std::error_code e;
      if (!fs::is_directory(entry.symlink_status(e))) continue;
      const bool ours = fs::exists(entry.path() / marker_file_name, e) || fs::is_empty(entry.path(), e);
      if (ours) fs::remove_all(entry.path(), e);
    }
  }
}

}  // namespace derrick::app
