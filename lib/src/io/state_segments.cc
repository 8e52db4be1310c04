#include "derrick/io/state_segments.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <string>

#include "derrick/input_error.h"
#include "derrick/io/text.h"

namespace derrick::io {

std::vector<long> ReadStateCodes(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot be read (expected a rig-state file, one code per line)");
  std::vector<long> codes;
  std::string line;
  for (long number = 1; std::getline(in, line); ++number) {
    const std::string_view text = Trim(line);
    if (text.empty()) continue;
    const std::string cell(text);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(cell.c_str(), &end, 10);
    if (end == cell.c_str() || *end != '\0' || errno != 0) {
      throw InputError(path.string() + ":" + std::to_string(number) + ": '" + cell +
                       "' is not a rig-state code (expected one integer per line)");
    }
    codes.push_back(v);
  }
  if (codes.empty()) throw InputError(path.string() + ": holds no rig-state code");
  return codes;
}

std::vector<std::pair<std::size_t, std::size_t>> StateRuns(const std::vector<long>& codes,
                                                            const std::vector<long>& wanted, std::size_t min_rows) {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  auto is_wanted = [&](long c) { return std::find(wanted.begin(), wanted.end(), c) != wanted.end(); };
  for (std::size_t i = 0; i < codes.size();) {
    if (!is_wanted(codes[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < codes.size() && is_wanted(codes[j + 1])) ++j;
    if (j - i + 1 >= std::max<std::size_t>(min_rows, 1)) runs.emplace_back(i, j);
    i = j + 1;
  }
  return runs;
}

}  // namespace derrick::io
