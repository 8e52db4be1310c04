#pragma once

// What a program that embeds the jobs (the Python module, python/) hooks into a job that runs on
// one of its threads: where the job's progress lines go, and a request to stop. The command-line
// program installs none: its progress goes to stderr, and SIGINT ends the process
// (interrupt_cleanup.h), which an embedder cannot allow (it would kill the Python interpreter).
//
//   std::atomic<bool> stop{false};
//   EmbeddingHooks hooks{.progress = [&](const std::string& line) { queue.Push(line); }, .stop = &stop};
//   ScopedEmbeddingHooks scope(&hooks);   // on the thread that runs the job
//   RunSimulateJob(job, options);         // throws StopRequested once stop is set (see below)
//
// A stop is cooperative: the job throws StopRequested at its next progress point (between
// simulation cases, solver iterations, fitted models: ProgressPrinter; before each figure:
// OutputDirectory::Plot and WaitForPlots) or, at the latest, when it would commit its output folder
// (OutputDirectory::Commit), so a stopped job leaves nothing: the staging folder is removed as for
// any other exception. A single long simulation case is not interrupted: lib's loops know nothing
// of this. Only the thread that installed the hooks
// throws; a job's worker threads (which have no hooks) never do.

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>

namespace derrick::app {

/// Thrown by a job whose embedder asked it to stop (EmbeddingHooks::stop).
class StopRequested final : public std::runtime_error {
 public:
  StopRequested() : std::runtime_error("stopped on request; nothing written") {}
};

struct EmbeddingHooks {
  /// Receives each progress line ("simulate job: 50 %  case 2 [0.4 s]", no terminal codes), at
  /// most one per `progress_interval_s` (the first and the last are never held back), from
  /// whichever thread reports it: it must be thread-safe. Empty: progress as without hooks.
  std::function<void(const std::string& line)> progress;
  double progress_interval_s = 1.0;
  /// Set by the embedder (from any thread) to stop the job; null: never stop.
  const std::atomic<bool>* stop = nullptr;
};

/// The hooks installed on the calling thread, or null (always null in the command-line program).
const EmbeddingHooks* CurrentEmbeddingHooks();

/// Installs `hooks` on the calling thread for its lifetime, then restores the previous ones.
class ScopedEmbeddingHooks final {
 public:
  explicit ScopedEmbeddingHooks(const EmbeddingHooks* hooks);
  ~ScopedEmbeddingHooks();
  ScopedEmbeddingHooks(const ScopedEmbeddingHooks&) = delete;
  ScopedEmbeddingHooks& operator=(const ScopedEmbeddingHooks&) = delete;

 private:
  const EmbeddingHooks* previous_;
};

/// Throws StopRequested if the calling thread's hooks ask to stop; otherwise does nothing.
void ThrowIfStopRequested();

}  // namespace derrick::app
