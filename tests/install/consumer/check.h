#pragma once

// The one check of the consumer programs: a failed check prints what was expected and is counted,
// so that a program reports every wrong value of a run, and Finish turns the count into the exit
// code that run_consumer.cmake tests.

#include <cstdio>

namespace consumer {

inline int& Failures() {
  static int failures = 0;
  return failures;
}

inline void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED %s\n", what);
    ++Failures();
  }
}

inline int Finish(const char* program) {
  if (Failures() == 0) std::printf("%s: ok\n", program);
  return Failures() == 0 ? 0 : 1;
}

}  // namespace consumer
