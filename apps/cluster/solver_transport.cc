#include "cluster/solver_transport.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "cluster/cluster.h"
#include "derrick/solvers/distributed.h"

namespace derrick::cluster {
namespace {

class MpiTransport final : public solvers::distributed::Transport {
 public:
  int rank() const override { return Rank(); }
  int size() const override { return Size(); }
  void Send(int destination, int tag, const std::string& bytes) override { cluster::Send(destination, tag, bytes); }
  // MPI's blocking probe polls at full speed; with the ranks of a launch sharing the cores (as on
  // one machine, or a rank's own threads beside it) that takes the core a block evaluation needs.
  // A poll that backs off to 50 µs costs nothing against a block (milliseconds to seconds).
  Message Receive() override {
    auto pause = std::chrono::microseconds(5);
    for (;;) {
      if (std::optional<cluster::Message> m = TryReceive()) return {m->source, m->tag, std::move(m->text)};
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::microseconds(50));
    }
  }
};

}  // namespace

void InstallSolverTransport() {
  static MpiTransport transport;
  if (Size() > 1) solvers::distributed::Install(&transport);
}

}  // namespace derrick::cluster
