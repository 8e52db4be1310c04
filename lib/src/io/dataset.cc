#include "derrick/io/dataset.h"

#include <set>

#include "derrick/input_error.h"

namespace derrick::io {

int Dataset::IndexOf(const std::string& n) const {
  for (size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

namespace {

// `index_allowed`: the caller (Column) accepts the index by its name, so it is listed with the
// channels; Find does not, and says so when it is asked for the index.
[[noreturn]] void NoChannel(const Dataset& d, const std::string& n, bool index_allowed) {
  std::string names;
  for (const Channel& c : d.channels) names += (names.empty() ? "" : ", ") + c.name;
  const bool has_index = d.index_kind != IndexKind::kSample;
  if (has_index && !index_allowed && n == d.index_name) {
    throw InputError(d.source + ": '" + n + "' is the index of the log, not a channel (channels: " + names + ")");
  }
  const std::string index = has_index && index_allowed ? "; index: " + d.index_name : std::string();
  throw InputError(d.source + ": no channel '" + n + "' (channels: " + names + index + ")");
}

}  // namespace

const Channel& Dataset::Find(const std::string& n) const {
  const int i = IndexOf(n);
  if (i >= 0) return channels[i];
  NoChannel(*this, n, false);
}

Channel Dataset::Column(const std::string& n) const {
  const int i = IndexOf(n);
  if (i >= 0) return channels[i];
  if (index_kind != IndexKind::kSample && n == index_name) return Channel{index_name, index_unit, index_source_unit, index};
  NoChannel(*this, n, true);
}

Channel& Dataset::Find(const std::string& n) {
  return const_cast<Channel&>(static_cast<const Dataset&>(*this).Find(n));
}

void Dataset::Validate() const {
  std::set<std::string> seen;
  for (const Channel& c : channels) {
    if (c.name.empty()) throw InputError(source + ": a channel has no name");
    if (!seen.insert(c.name).second) throw InputError(source + ": two channels are named '" + c.name + "'");
    if (c.values.size() != index.size()) {
      throw InputError(source + ": channel '" + c.name + "' has " + std::to_string(c.values.size()) + " values for " +
                       std::to_string(index.size()) + " rows");
    }
  }
  for (size_t i = 0; i < index.size(); ++i) {
    if (!std::isfinite(index[i])) throw InputError(source + ": row " + std::to_string(i + 1) + ": the index is not finite");
    if (i > 0 && !(index[i] > index[i - 1])) {
      throw InputError(source + ": row " + std::to_string(i + 1) + ": the index " + index_name +
                       " is not strictly increasing (duplicate or out of order)");
    }
  }
  if (sample_time < 0.0 || !std::isfinite(sample_time)) throw InputError(source + ": the sample time must be >= 0");
}

}  // namespace derrick::io
