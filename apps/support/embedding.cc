#include "support/embedding.h"

namespace derrick::app {
namespace {
// Per thread, so that a job's worker threads, and jobs run at the same time on other threads of the
// embedder, are unaffected by one job's hooks.
thread_local const EmbeddingHooks* current_hooks = nullptr;
}  // namespace

const EmbeddingHooks* CurrentEmbeddingHooks() { return current_hooks; }

ScopedEmbeddingHooks::ScopedEmbeddingHooks(const EmbeddingHooks* hooks) : previous_(current_hooks) {
  current_hooks = hooks;
}

ScopedEmbeddingHooks::~ScopedEmbeddingHooks() { current_hooks = previous_; }

void ThrowIfStopRequested() {
  const EmbeddingHooks* hooks = current_hooks;
  if (hooks != nullptr && hooks->stop != nullptr && hooks->stop->load(std::memory_order_relaxed)) throw StopRequested();
}

}  // namespace derrick::app
