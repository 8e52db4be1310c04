#pragma once

// DERRICK_CHECK(condition, message): an always-on check of a contract between derrick's own parts.
// It is for programmer errors, not for bad input:
//
//   DERRICK_CHECK(nf <= kMaxOrder, "nf " + std::to_string(nf) + " above the orders ValidateOeOrders admits");
//
// - Use it where a violated condition means derrick called itself wrongly (sizes that disagree between
//   internal calls, a buffer too small for what every front door already validated), so that the bug
//   stops with file and line instead of running on into memory that is not there.
// - Do not use it for anything a job file, a data file or a library caller's data can cause: that is
//   InputError (input_error.h), whose message tells the user what to fix, and which the command line
//   reports with exit code 2. An InternalError is never the user's fault.
// - It stays on in release builds (unlike assert): the conditions are cheap and the alternative is
//   undefined behaviour. Keep it out of the innermost loops; check once before them.
// - `message` is evaluated only when the check fails, so building a string there costs nothing.

#include <stdexcept>
#include <string>

namespace derrick {

/// A broken internal contract: a bug in derrick, not bad input. what() reads
/// "internal error at <file>:<line>: <condition> failed: <message>". Derived from std::logic_error,
/// deliberately not from InputError, so that no handler of bad input swallows it.
class InternalError final : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

namespace internal {

[[noreturn]] inline void FailCheck(const char* file, int line, const char* condition, const std::string& message) {
  throw InternalError("internal error at " + std::string(file) + ":" + std::to_string(line) + ": " + condition +
                      " failed: " + message);
}

}  // namespace internal
}  // namespace derrick

#define DERRICK_CHECK(condition, message)                                            \
  do {                                                                               \
    if (!(condition)) ::derrick::internal::FailCheck(__FILE__, __LINE__, #condition, (message)); \
  } while (false)
