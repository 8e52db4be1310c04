// libFuzzer target for the CSV dataset reader (see fuzz/CMakeLists.txt). An InputError is the
// expected answer to bad input; a crash, a sanitizer report, another exception or a hang is a bug.
// The options are drawn from the first byte, so that the index, kind and delimiter paths are
// reached too, not only the defaults.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "derrick/input_error.h"
#include "derrick/io/csv_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  derrick::io::CsvOptions options;
  if (size > 0) {
    const uint8_t flags = data[0];
    if (flags & 1) options.index_column = "t";
    static constexpr const char* kKinds[] = {"auto", "time", "depth", "sample"};
    options.index_kind = kKinds[(flags >> 1) & 3];
    static constexpr char kDelimiters[] = {0, ',', ';', ' '};
    options.delimiter = kDelimiters[(flags >> 3) & 3];
    if (flags & 32) options.sample_time = 0.5;
    options.to_si = (flags & 64) == 0;
    ++data;
    --size;
  }
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    derrick::io::ParseCsvDataset(text, "fuzz.csv", options);
  } catch (const derrick::InputError&) {
  }
  return 0;
}
