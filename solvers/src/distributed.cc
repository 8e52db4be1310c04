#include "derrick/solvers/distributed.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "derrick/input_error.h"
#include "distributed_protocol.h"
#include "least_squares_evaluator.h"

namespace derrick::solvers::distributed {
namespace {

Transport* g_transport = nullptr;
TrafficCounters g_traffic;
std::atomic<int> g_inside_items{0};
std::mutex g_traffic_mutex;

Transport& Installed() {
  if (!g_transport) throw std::logic_error("distributed: no transport installed");
  return *g_transport;
}

// What a rank's exception becomes on the others: an InputError stays one (the job exits 2 there
// too), anything else is a failure of the job.
enum class ErrorKind : std::uint8_t { kInput, kOther };

void SendToAll(int tag, const std::string& bytes) {
  for (int r = 1; r < Size(); ++r) Send(r, tag, bytes);
}

std::string SerializeError(const std::exception_ptr& error) {
  ByteWriter w;
  try {
    std::rethrow_exception(error);
  } catch (const InputError& e) {
    w.Put(ErrorKind::kInput);
    w.Put(std::string(e.what()));
  } catch (const std::exception& e) {
    w.Put(ErrorKind::kOther);
    w.Put(std::string(e.what()));
  } catch (...) {
    w.Put(ErrorKind::kOther);
    w.Put(std::string("unknown exception"));
  }
  return std::move(w.bytes());
}

[[noreturn]] void ThrowError(const std::string& bytes) {
  ByteReader r(bytes);
  const auto kind = r.Get<ErrorKind>();
  const std::string what = r.GetString();
  if (kind == ErrorKind::kInput) throw InputError(what);
  throw std::runtime_error(what + " (on rank 0)");
}

[[noreturn]] void ProtocolError(const Transport::Message& m, const char* expected) {
  throw std::logic_error("distributed: rank " + std::to_string(Rank()) + " received tag " + std::to_string(m.tag) +
                         " from rank " + std::to_string(m.source) + " while it expected " + expected);
}

}  // namespace

void PutSolverOutcome(ByteWriter& w, const SolverOutcome& o) {
  w.Put(o.status);
  w.Put(o.termination);
  w.Put(o.iterations);
  w.Put(o.final_cost);
  w.Put(o.optimality);
  w.Put(o.optimality_tolerance);
}

void GetSolverOutcome(ByteReader& r, SolverOutcome& o) {
  o.status = r.Get<SolverStatus>();
  o.termination = r.GetString();
  o.iterations = r.Get<int>();
  o.final_cost = r.Get<double>();
  o.optimality = r.Get<double>();
  o.optimality_tolerance = r.Get<double>();
}

bool InsideItems() { return g_inside_items.load() > 0; }

void Install(Transport* transport) { g_transport = transport; }
bool Active() { return g_transport != nullptr && g_transport->size() > 1; }
int Rank() { return Active() ? g_transport->rank() : 0; }
int Size() { return Active() ? g_transport->size() : 1; }

TrafficCounters Traffic() {
  std::lock_guard<std::mutex> lock(g_traffic_mutex);
  return g_traffic;
}

void Send(int destination, int tag, const std::string& bytes) {
  Installed().Send(destination, tag, bytes);
  std::lock_guard<std::mutex> lock(g_traffic_mutex);
  ++g_traffic.messages_sent;
  g_traffic.bytes_sent += static_cast<std::int64_t>(bytes.size());
}

std::optional<Transport::Message> TryReceive() {
  std::optional<Transport::Message> m = Installed().TryReceive();
  if (m) {
    std::lock_guard<std::mutex> lock(g_traffic_mutex);
    ++g_traffic.messages_received;
    g_traffic.bytes_received += static_cast<std::int64_t>(m->bytes.size());
  }
  return m;
}

Transport::Message Receive() {
  auto pause = std::chrono::microseconds(5);
  for (;;) {
    if (std::optional<Transport::Message> m = TryReceive()) return std::move(*m);
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(500));
  }
}

void CountEvaluation() {
  std::lock_guard<std::mutex> lock(g_traffic_mutex);
  ++g_traffic.evaluations;
}

std::string SerializeResult(const LeastSquaresResult& x) {
  ByteWriter w;
  PutSolverOutcome(w, x);
  w.Put(x.method);
  w.Put(x.initial_cost);
  for (int v : {x.successful_steps, x.unsuccessful_steps, x.extrapolations, x.jacobian_evaluations, x.residual_evaluations,
                x.polish_evaluations}) {
    w.Put(v);
  }
  w.Put(x.polished);
  w.Put(x.polish_initial_cost);
  for (double v : {x.wall_s, x.linear_solver_s, x.evaluation_s}) w.Put(v);
  w.Put(static_cast<std::uint64_t>(x.parameters.size()));
  for (const auto& p : x.parameters) w.Put(p);
  w.Put(static_cast<std::uint64_t>(x.active_bounds.size()));
  for (const ActiveBound& a : x.active_bounds) {
    w.Put(a.parameter_set);
    w.Put(a.index);
    w.Put(a.name);
    w.Put(a.upper);
    w.Put(a.multiplier);
    w.Put(a.consistent);
  }
  w.Put(static_cast<std::uint64_t>(x.history.size()));
  for (const IterationReport& h : x.history) {
    w.Put(h.iteration);
    w.Put(h.cost);
    w.Put(h.elapsed_s);
    w.Put(h.step_accepted);
    w.Put(h.optimality);
  }
  w.Put(x.block_costs_initial);
  w.Put(x.block_costs_final);
  return std::move(w.bytes());
}

LeastSquaresResult DeserializeResult(const std::string& bytes) {
  ByteReader r(bytes);
  LeastSquaresResult x;
  GetSolverOutcome(r, x);
  x.method = r.GetString();
  x.initial_cost = r.Get<double>();
  for (int* v : {&x.successful_steps, &x.unsuccessful_steps, &x.extrapolations, &x.jacobian_evaluations, &x.residual_evaluations,
                 &x.polish_evaluations}) {
    *v = r.Get<int>();
  }
  x.polished = r.Get<bool>();
  x.polish_initial_cost = r.Get<double>();
  for (double* v : {&x.wall_s, &x.linear_solver_s, &x.evaluation_s}) *v = r.Get<double>();
  x.parameters.resize(r.Get<std::uint64_t>());
  for (auto& p : x.parameters) p = r.GetDoubles();
  x.active_bounds.resize(r.Get<std::uint64_t>());
  for (ActiveBound& a : x.active_bounds) {
    a.parameter_set = r.Get<int>();
    a.index = r.Get<int>();
    a.name = r.GetString();
    a.upper = r.Get<bool>();
    a.multiplier = r.Get<double>();
    a.consistent = r.Get<bool>();
  }
  x.history.resize(r.Get<std::uint64_t>());
  for (IterationReport& h : x.history) {
    h.iteration = r.Get<int>();
    h.cost = r.Get<double>();
    h.elapsed_s = r.Get<double>();
    h.step_accepted = r.Get<bool>();
    h.optimality = r.Get<double>();
  }
  x.block_costs_initial = r.GetDoubles();
  x.block_costs_final = r.GetDoubles();
  if (!r.done()) throw std::runtime_error("distributed: a solve's result message is longer than its contents");
  return x;
}

LeastSquaresResult ServeSolve(const LeastSquaresProblem& problem, const LeastSquaresOptions& options) {
  const ProblemLayout layout(problem);
  LeastSquaresOptions local = options;
  local.distribute = false;  // this rank's evaluator computes what it is sent, here
  const ProblemEvaluator evaluator(problem, layout, local);
  const int n = layout.num_variables, blocks = static_cast<int>(problem.blocks.size());
  // The blocks this rank is sent are evaluated on its --threads threads (rank 0 sends that many
  // ahead); only this thread talks to the transport (MPI_THREAD_FUNNELED).
  struct Request {
    int block = 0;
    bool with_jacobian = false;
    Eigen::VectorXd z;
  };
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<Request> pending;
  std::vector<std::string> finished;
  std::exception_ptr error;
  bool stop = false;
  const auto work = [&] {
    Eigen::VectorXd residuals;
    RowMajorMatrix jacobian;
    for (;;) {
      Request r;
      {
        std::unique_lock<std::mutex> lock(mutex);
        ready.wait(lock, [&] { return stop || !pending.empty(); });
        if (pending.empty()) return;
        r = std::move(pending.front());
        pending.pop_front();
      }
      try {
        const bool ok = evaluator.EvaluateBlock(r.block, r.z, residuals, r.with_jacobian ? &jacobian : nullptr);
        ByteWriter out;
        out.Put(r.block);
        out.Put(ok);
        if (ok) {
          out.Put(residuals.data(), static_cast<std::size_t>(residuals.size()));
          if (r.with_jacobian) out.Put(jacobian.data(), static_cast<std::size_t>(jacobian.size()));
        }
        std::lock_guard<std::mutex> lock(mutex);
        finished.push_back(std::move(out.bytes()));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  struct Join {
    std::mutex& mutex;
    std::condition_variable& ready;
    bool& stop;
    std::vector<std::thread>& pool;
    ~Join() {
      {
        std::lock_guard<std::mutex> lock(mutex);
        stop = true;
      }
      ready.notify_all();
      for (std::thread& t : pool) t.join();
    }
  } join{mutex, ready, stop, pool};
  for (int t = 0; t < std::max(1, options.threads); ++t) pool.emplace_back(work);
  auto pause = std::chrono::microseconds(5);
  for (;;) {
    std::vector<std::string> results;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (error) std::rethrow_exception(error);
      results.swap(finished);
    }
    for (const std::string& r : results) Send(0, kTagBlockResult, r);
    std::optional<Transport::Message> m = TryReceive();
    if (!m) {
      if (results.empty()) {
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, std::chrono::microseconds(500));
      }
      continue;
    }
    pause = std::chrono::microseconds(5);
    if (m->tag == kTagSolveEnd) return DeserializeResult(m->bytes);
    if (m->tag == kTagSolveError) ThrowError(m->bytes);
    if (m->tag != kTagBlock) ProtocolError(*m, "a block of the solve");
    ByteReader in(m->bytes);
    Request r;
    r.block = in.Get<int>();
    r.with_jacobian = in.Get<bool>();
    r.z.resize(n);
    in.GetDoubles(r.z.data(), static_cast<std::size_t>(n));
    if (r.block < 0 || r.block >= blocks) ProtocolError(*m, "a block that exists");
    {
      std::lock_guard<std::mutex> lock(mutex);
      pending.push_back(std::move(r));
    }
    ready.notify_one();
  }
}

LeastSquaresResult LeadSolve(const std::function<LeastSquaresResult()>& solve) {
  LeastSquaresResult result;
  try {
    result = solve();
  } catch (...) {
    SendToAll(kTagSolveError, SerializeError(std::current_exception()));
    throw;
  }
  SendToAll(kTagSolveEnd, SerializeResult(result));
  return result;
}

std::vector<std::string> GatherToRoot(const std::string& mine) {
  if (!Active()) return {mine};
  if (Rank() != 0) {
    Send(0, kTagGather, mine);
    return {};
  }
  std::vector<std::string> all(static_cast<size_t>(Size()));
  all[0] = mine;
  for (int received = 1; received < Size(); ++received) {
    Transport::Message m = Receive();
    if (m.tag != kTagGather) ProtocolError(m, "a rank's gathered bytes");
    all.at(static_cast<size_t>(m.source)) = std::move(m.bytes);
  }
  return all;
}

std::vector<std::string> ForEachItem(int count, int threads, const std::function<std::string(int)>& run) {
  std::vector<std::string> results(static_cast<size_t>(std::max(0, count)));
  struct Inside {
    Inside() { ++g_inside_items; }
    ~Inside() { --g_inside_items; }
  } inside;
  std::atomic<int> next{0};
  std::exception_ptr local_error;
  std::mutex error_mutex;
  const auto work = [&] {
    try {
      for (int i = next++; i < count; i = next++) results[i] = run(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!local_error) local_error = std::current_exception();
      next = count;  // hand out nothing more
    }
  };
  const int local_threads = std::max(1, std::min(threads, count));
  if (!Active()) {
    std::vector<std::thread> pool;
    for (int t = 1; t < local_threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (local_error) std::rethrow_exception(local_error);
    return results;
  }
  if (Rank() != 0) {
    // Items until rank 0 says they are all done; then everyone's results.
    for (;;) {
      const Transport::Message m = Receive();
      if (m.tag == kTagItemsEnd) {
        ByteReader in(m.bytes);
        for (auto& r : results) r = in.GetString();
        return results;
      }
      if (m.tag == kTagSolveError) ThrowError(m.bytes);
      if (m.tag != kTagItem) ProtocolError(m, "an item");
      const int i = ByteReader(m.bytes).Get<int>();
      ByteWriter out;
      out.Put(i);
      out.Put(run(i));  // an exception here ends the launch (the caller aborts)
      Send(0, kTagItemResult, out.bytes());
    }
  }
  // Rank 0: its threads take items from the same counter as the other ranks; this thread hands
  // them out and collects.
  std::vector<std::thread> pool;
  for (int t = 0; t < local_threads; ++t) pool.emplace_back(work);
  int outstanding = 0;
  const auto hand_out = [&](int rank) {
    const int i = next++;
    if (i >= count) return;
    ByteWriter w;
    w.Put(i);
    Send(rank, kTagItem, w.bytes());
    ++outstanding;
  };
  for (int r = 1; r < Size(); ++r) hand_out(r);
  while (outstanding > 0) {
    const Transport::Message m = Receive();
    if (m.tag != kTagItemResult) ProtocolError(m, "an item's result");
    ByteReader in(m.bytes);
    const int i = in.Get<int>();
    results.at(static_cast<size_t>(i)) = in.GetString();
    --outstanding;
    hand_out(m.source);
  }
  for (std::thread& t : pool) t.join();
  if (local_error) {
    SendToAll(kTagSolveError, SerializeError(local_error));
    std::rethrow_exception(local_error);
  }
  ByteWriter all;
  for (const auto& r : results) all.Put(r);
  SendToAll(kTagItemsEnd, all.bytes());
  return results;
}

}  // namespace derrick::solvers::distributed
