#include "cluster/solver_transport.h"

#include <optional>

#include "cluster/cluster.h"
#include "derrick/solvers/distributed.h"

namespace derrick::cluster {
namespace {

class MpiTransport final : public solvers::distributed::Transport {
 public:
  int rank() const override { return Rank(); }
  int size() const override { return Size(); }
  void Send(int destination, int tag, const std::string& bytes) override { cluster::Send(destination, tag, bytes); }
  std::optional<Message> TryReceive() override {
    if (std::optional<cluster::Message> m = cluster::TryReceive()) return Message{m->source, m->tag, std::move(m->text)};
    return std::nullopt;
  }
};

}  // namespace

void InstallSolverTransport() {
  static MpiTransport transport;
  if (Size() > 1) solvers::distributed::Install(&transport);
}

}  // namespace derrick::cluster
