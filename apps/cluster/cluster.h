#pragma once

// derrick on a cluster (issue 19): the processes of one `mpirun`/`srun` launch, as a rank and a
// size and text messages between ranks. Built on MPI where CMake found it (DERRICK_HAVE_MPI);
// without MPI, or when `derrick` is started without a launcher, it is one rank of one and every
// job runs as it always has.
//
//   cluster::Session session(argc, argv);   // in main(): MPI_Init only under a launcher
//   if (cluster::Size() > 1) ...            // then the work is shared (job/sweep.cc)
//
// Messages are whole strings (a case's index, a case's summary as JSON): the work handed out is
// coarse (one sweep case is a whole run), so the cost of text is nothing against it.

#include <optional>
#include <string>

namespace derrick::cluster {

/// Initialises MPI if this process was started by an MPI launcher (mpirun, srun), and finalises it
/// when destroyed. One per process, in main().
class Session final {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

int Rank();  ///< 0 without MPI
int Size();  ///< 1 without MPI
/// Whether this build has MPI at all (derrick --version says it).
bool Available();

struct Message {
  int source = 0, tag = 0;
  std::string text;
};

/// Blocking point-to-point messages (MPI_Send / MPI_Probe + MPI_Recv on MPI_COMM_WORLD). Throw
/// std::logic_error without MPI (one rank has no one to talk to).
void Send(int destination, int tag, const std::string& text);
/// From any rank, any tag.
Message Receive();
/// A message if one is waiting, else nothing at once (MPI_Iprobe): for a rank that also works
/// between messages instead of spinning in a blocking receive.
std::optional<Message> TryReceive();

/// Ends every rank of the launch with `code` (MPI_Abort): for a failure that leaves the others
/// waiting for a message that will never come. Without MPI, std::exit(code).
[[noreturn]] void Abort(int code);

}  // namespace derrick::cluster
