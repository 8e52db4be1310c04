// libFuzzer target for the LAS 2.0 reader (see fuzz/CMakeLists.txt), the one parser derrick
// writes itself (DESIGN.md §2). An InputError is the expected answer to bad input; a crash, a
// sanitizer report, another exception or a hang is a bug.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "derrick/input_error.h"
#include "derrick/io/las_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    derrick::io::ParseLas(text, "fuzz.las");
  } catch (const derrick::InputError&) {
  }
  return 0;
}
