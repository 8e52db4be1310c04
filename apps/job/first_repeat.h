#pragma once

// The first value of a list that an earlier one repeats: for the job keys whose entries must
// differ (section counts, laws, channels, swept values).

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

namespace derrick::app {

template <class T>
std::optional<T> FirstRepeat(const std::vector<T>& values) {
  for (size_t i = 1; i < values.size(); ++i) {
    const auto end = values.begin() + static_cast<std::ptrdiff_t>(i);
    if (std::find(values.begin(), end, values[i]) != end) return values[i];
  }
  return std::nullopt;
}

}  // namespace derrick::app
