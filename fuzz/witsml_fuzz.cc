// libFuzzer target for the WITSML 1.4.1.x log reader (fuzz/CMakeLists.txt explains how to run
// it). InputError is the documented answer to bad input; anything else escaping, a crash or a
// sanitizer report is a bug. Seed it with a small valid <logs> document: the interesting paths
// (curve lists, units, rows, time stamps) are only reached past a well-formed XML prefix.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "derrick/input_error.h"
#include "derrick/io/witsml_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view xml(reinterpret_cast<const char*>(data), size);
  for (const bool skip : {false, true}) {
    try {
      derrick::io::ParseWitsmlLogs(xml, "fuzz.xml", {.skip_unknown_units = skip});
    } catch (const derrick::InputError&) {
    }
  }
  return 0;
}
