#pragma once

#include <catch2/catch.hpp>

// A test whose input is not on this machine (../shared/data, gnuplot, a matio with HDF5) says what
// is missing and stops. ctest reports it as skipped, not passed: tests/CMakeLists.txt gives every
// discovered test SKIP_REGULAR_EXPRESSION on this prefix, which Catch prints for a WARN whether the
// test passes or not.
#define DERRICK_SKIP(reason)          \
  do {                                \
    WARN("SKIPPED: " << reason);      \
    return;                           \
  } while (false)
