#include "run_control.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <iostream>
#include <mutex>
#include <optional>
#include <streambuf>
#include <thread>
#include <utility>
#include <vector>

#include "derrick/check.h"
#include "derrick/input_error.h"
#include "support/embedding.h"

namespace derrick::python {
namespace {

enum class Level { kInfo, kWarning };

// Lines from the job's threads, handed to Python's logging by the calling thread, which holds the
// GIL: no job thread ever takes the GIL.
class LineQueue {
 public:
  void Push(Level level, std::string line) {
    std::lock_guard lock(mutex_);
    lines_.emplace_back(level, std::move(line));
  }
  std::vector<std::pair<Level, std::string>> Take() {
    std::lock_guard lock(mutex_);
    return std::exchange(lines_, {});
  }

 private:
  std::mutex mutex_;
  std::vector<std::pair<Level, std::string>> lines_;
};

// std::cerr of a run: each whole line becomes a WARNING, and all of it is kept for the caller.
class CapturedStderr final : public std::streambuf {
 public:
  explicit CapturedStderr(LineQueue* queue) : queue_(queue), previous_(std::cerr.rdbuf(this)) {}
  ~CapturedStderr() override {
    std::cerr.rdbuf(previous_);
    std::lock_guard lock(mutex_);
    if (!line_.empty()) queue_->Push(Level::kWarning, std::exchange(line_, {}));
  }
  std::string text() {
    std::lock_guard lock(mutex_);
    return all_;
  }

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    const char ch = static_cast<char>(c);
    xsputn(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard lock(mutex_);
    all_.append(s, static_cast<size_t>(n));
    for (std::streamsize i = 0; i < n; ++i) {
      if (s[i] == '\n') {
        queue_->Push(Level::kWarning, std::exchange(line_, {}));
      } else {
        line_ += s[i];
      }
    }
    return n;
  }

 private:
  LineQueue* queue_;
  std::streambuf* previous_;
  std::mutex mutex_;
  std::string line_, all_;
};

// A handler's Exception is dropped (logging reports its own handler errors on stderr); a
// KeyboardInterrupt (or any BaseException) that arrives while a line is logged goes to the caller,
// which stops the job with it.
void Flush(LineQueue& queue, const py::object& logger) {
  for (auto& [level, line] : queue.Take()) {
    try {
      logger.attr(level == Level::kInfo ? "info" : "warning")(line);
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_Exception)) throw;
    }
  }
}

}  // namespace

std::string RunInterruptible(const std::function<void()>& job) {
  static std::mutex one_run_at_a_time;
  // A logging handler that calls derrick while a job runs on this thread would wait for itself.
  thread_local bool running_here = false;
  if (running_here) throw std::runtime_error("derrick: a job cannot be started from inside another (e.g. from a logging handler of its progress)");
  struct Running {
    Running() { running_here = true; }
    ~Running() { running_here = false; }
  } running;
  const py::object logger = py::module_::import("logging").attr("getLogger")("derrick");
  std::unique_lock<std::mutex> run_lock(one_run_at_a_time, std::defer_lock);
  {
    py::gil_scoped_release release;
    run_lock.lock();
  }
  LineQueue queue;
  std::atomic<bool> stop{false};
  app::EmbeddingHooks hooks;
  hooks.progress = [&queue](const std::string& line) { queue.Push(Level::kInfo, line); };
  hooks.stop = &stop;

  std::exception_ptr error;
  std::mutex done_mutex;
  std::condition_variable done_cv;
  bool done = false;
  std::optional<py::error_already_set> interrupt;
  std::string captured;
  {
    CapturedStderr stderr_capture(&queue);
    std::thread worker([&] {
      app::ScopedEmbeddingHooks scope(&hooks);
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard lock(done_mutex);
      done = true;
      done_cv.notify_all();
    });
    // Nothing below may leave the loop before the worker is joined: a Python error (a
    // KeyboardInterrupt from Python's signal handlers, which PyErr_CheckSignals runs — a no-op off the
    // main thread — or from a logging call) stops the job and is raised once it has unwound.
    auto stop_with = [&](py::error_already_set& e) {
      if (!interrupt) interrupt.emplace(std::move(e));
      stop = true;
    };
    for (;;) {
      bool finished;
      {
        py::gil_scoped_release release;
        std::unique_lock lock(done_mutex);
        finished = done_cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; });
      }
      try {
        Flush(queue, logger);
        if (!interrupt && PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (py::error_already_set& e) {
        stop_with(e);
      }
      if (finished) break;
    }
    worker.join();
    captured = stderr_capture.text();
  }
  try {
    Flush(queue, logger);
  } catch (py::error_already_set& e) {
    if (!interrupt) interrupt.emplace(std::move(e));
  }
  if (interrupt) throw *interrupt;
  if (error) std::rethrow_exception(error);
  return captured;
}

void RegisterErrors(py::module_& m) {
  (void)m;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const InternalError& e) {
      const std::string message = std::string(e.what()) + "\nThis is a bug in derrick, not in the job; please report it with the job.";
      PyErr_SetString(PyExc_RuntimeError, message.c_str());
    } catch (const app::StopRequested& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });
}

}  // namespace derrick::python
