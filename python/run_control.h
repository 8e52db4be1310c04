#pragma once

// How a long call runs under Python (docs/python.md, "Errors, progress and Ctrl-C"):
//   - on a worker thread, with the GIL released, so other Python threads run meanwhile;
//   - the job's progress lines (support/progress.h) go to logging.getLogger("derrick") at INFO, and
//     what it writes on std::cerr (warnings, a failure's message) at WARNING;
//   - Ctrl-C: the calling thread, woken every 50 ms, runs Python's signal handlers
//     (PyErr_CheckSignals); a KeyboardInterrupt asks the job to stop (support/embedding.h: at its
//     next progress point, at the latest before it commits its folder, so nothing is left), and is
//     raised once the job has unwound. The module installs no signal handler of its own: SIGINT
//     stays Python's (the CLI's handler, interrupt_cleanup.h, ends the process, which a module
//     must never do).
// One job runs at a time in a process (std::cerr is captured per run); a second Python thread's
// call waits, without the GIL, for the first to finish.

#include <functional>
#include <string>

#include <pybind11/pybind11.h>

namespace derrick::python {
namespace py = pybind11;

/// Runs `job` as described above and returns what it wrote on std::cerr. `job` must not touch
/// Python objects. Its exception is rethrown on the calling thread (translated by RegisterErrors).
std::string RunInterruptible(const std::function<void()>& job);

/// derrick::InputError → ValueError (the same located message), InternalError → RuntimeError
/// (saying it is a bug in derrick), StopRequested → KeyboardInterrupt; other std::exceptions are
/// pybind11's RuntimeError.
void RegisterErrors(py::module_& m);

}  // namespace derrick::python
