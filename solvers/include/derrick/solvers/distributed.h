#pragma once

// Least squares across the ranks of one MPI launch (issue 19). derrick::solvers knows no MPI: the
// program installs a Transport (apps/cluster implements it on MPI) and every rank then runs the
// same job code. A solve that asks for it (LeastSquaresOptions::distribute) runs on rank 0 only;
// there each evaluation's residual blocks are handed out one by one to whichever rank is free,
// rank 0's own threads included, and every other rank evaluates the blocks it is sent with the
// same code and returns their residuals and Jacobian blocks. Rank 0 stores each block where a
// one-process run would have computed it, so the solver sees the same numbers bit for bit for any
// number of ranks, and at the end every rank receives the result (or the InputError) and goes on
// with the job exactly as rank 0 does.
//
// ForEachItem shares out independent items the same way (multi-start fits, ROP windows): each item
// is run by one rank, and every rank gets every item's result.
//
// Without an installed transport (or on one rank) nothing here changes anything.

#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "derrick/solvers/solver_status.h"

namespace derrick::solvers {
struct LeastSquaresResult;
}

namespace derrick::solvers::distributed {

/// Point-to-point messages between the ranks of the launch. Implemented by the program.
class Transport {
 public:
  struct Message {
    int source = 0, tag = 0;
    std::string bytes;
  };
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual void Send(int destination, int tag, const std::string& bytes) = 0;
  /// A waiting message from any rank, any tag, or nothing at once. (The waits of this layer poll
  /// it with a short sleep: MPI's blocking receive spins a core at full speed, which on a machine
  /// shared by ranks and their threads takes the core a block evaluation needs.)
  virtual std::optional<Message> TryReceive() = 0;
};

/// Installs the launch's transport (not owned; nullptr uninstalls). In main(), before any job.
void Install(Transport* transport);
/// True when a transport with more than one rank is installed.
bool Active();
int Rank();  ///< 0 when not Active()
int Size();  ///< 1 when not Active()

/// What rank 0 sent and received for the distributed solves and items so far (the benchmark's
/// bytes and messages per iteration).
struct TrafficCounters {
  std::int64_t messages_sent = 0, messages_received = 0;
  std::int64_t bytes_sent = 0, bytes_received = 0;
  std::int64_t evaluations = 0;  ///< distributed evaluations (one per residual or Jacobian pass of the solver)
};
TrafficCounters Traffic();

/// Runs run(i) for i = 0..count-1 over every rank (rank 0's `threads` threads included), one item
/// at a time to whichever is free, and returns every item's result, in item order, on every rank.
/// Every rank must call it at the same point of the job with the same count. Not Active(): the
/// items run here, on `threads` threads. An exception in an item on rank 0 is rethrown there after
/// the others were told to stop; one on another rank ends the launch (the caller's Abort).
std::vector<std::string> ForEachItem(int count, int threads, const std::function<std::string(int)>& run);
/// Every rank's `mine`, indexed by rank, on rank 0 (empty on the others). Every rank must call it
/// at the same point of the job.
std::vector<std::string> GatherToRoot(const std::string& mine);

/// True while this process runs ForEachItem's items: a solve inside an item is local whatever its
/// options say (the items of several ranks cannot share one set of ranks).
bool InsideItems();

// ---- Exact binary (de)serialisation of the values the ranks exchange -----------------------------

/// Appends values as their bytes: doubles round-trip exactly (NaN and ±inf included).
class ByteWriter {
 public:
  template <typename T>
    requires std::is_arithmetic_v<T> || std::is_enum_v<T>
  void Put(T value) {
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void Put(const std::string& s) {
    Put(static_cast<std::uint64_t>(s.size()));
    bytes_.append(s);
  }
  void Put(const std::vector<double>& v) {
    Put(static_cast<std::uint64_t>(v.size()));
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  }
  void Put(const double* data, std::size_t n) {
    Put(static_cast<std::uint64_t>(n));
    bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads what ByteWriter wrote, in the same order. std::runtime_error on a short message.
class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <typename T>
    requires std::is_arithmetic_v<T> || std::is_enum_v<T>
  T Get() {
    T value;
    std::memcpy(&value, Take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string GetString() {
    const auto n = Get<std::uint64_t>();
    return std::string(Take(n), n);
  }
  std::vector<double> GetDoubles() {
    const auto n = Get<std::uint64_t>();
    std::vector<double> v(n);
    if (n > 0) std::memcpy(v.data(), Take(n * sizeof(double)), n * sizeof(double));
    return v;
  }
  /// Into `out`, which must have room for exactly the stored count.
  void GetDoubles(double* out, std::size_t expected) {
    const auto n = Get<std::uint64_t>();
    if (n != expected) throw std::runtime_error("distributed: a message holds " + std::to_string(n) + " values, expected " + std::to_string(expected));
    if (n > 0) std::memcpy(out, Take(n * sizeof(double)), n * sizeof(double));
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  const char* Take(std::size_t n) {
    if (bytes_.size() - at_ < n) throw std::runtime_error("distributed: a message is shorter than its contents");
    const char* p = bytes_.data() + at_;
    at_ += n;
    return p;
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

/// A SolverOutcome's fields (status, termination, iterations, final cost, optimality and its
/// tolerance), for the results that derive from it.
void PutSolverOutcome(ByteWriter& w, const SolverOutcome& outcome);
void GetSolverOutcome(ByteReader& r, SolverOutcome& outcome);

/// A whole least-squares result (history, parameters, active bounds, block costs), exactly: what
/// rank 0's solve sends every rank at its end, and a shared start of a multi-start fit its result.
std::string SerializeResult(const LeastSquaresResult& result);
LeastSquaresResult DeserializeResult(const std::string& bytes);

}  // namespace derrick::solvers::distributed
