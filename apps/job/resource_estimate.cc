#include "job/resource_estimate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "derrick/input_error.h"
#include "support/number_format.h"

namespace derrick::app {

double ResourceEstimate::memory_bytes() const {
  double total = 0;
  for (const Allocation& a : allocations) total += a.bytes;
  return total;
}

std::string FormatBytes(double bytes) {
  const char* units[] = {"B", "kiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) bytes /= 1024.0, ++u;
  return FormatNumber(bytes, 3) + " " + units[u];
}

double ParseMemorySize(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  double value = 0;
  std::string unit;
  if (!(in >> value)) throw InputError(where + ": expected a memory size such as \"16 GiB\", got \"" + text + "\"");
  std::getline(in, unit);
  unit.erase(std::remove_if(unit.begin(), unit.end(), [](unsigned char c) { return std::isspace(c); }), unit.end());
  double factor = 0;
  for (const auto& [name, f] : std::vector<std::pair<std::string, double>>{
           {"", 1}, {"B", 1}, {"kB", 1e3}, {"MB", 1e6}, {"GB", 1e9}, {"TB", 1e12},
           {"KiB", 1024.0}, {"kiB", 1024.0}, {"MiB", 1048576.0}, {"GiB", 1073741824.0}, {"TiB", 1099511627776.0}}) {
    if (unit == name) factor = f;
  }
  if (factor == 0 || !(value > 0) || !std::isfinite(value)) {
    throw InputError(where + ": expected a positive memory size in B, kB, MB, GB, TB, KiB, MiB, GiB or TiB, got \"" +
                     text + "\"");
  }
  return value * factor;
}

ResourceLimits ReadResourceLimits(const JobTable& root, const RunOptions& options) {
  ResourceLimits limits;
  if (const auto r = root.OptionalTable("resources")) {
    if (r->Has("max_memory")) {
      limits.max_memory_bytes = r->TypeOf("max_memory") == "string" ? ParseMemorySize(r->String("max_memory"), r->Where("max_memory"))
                                                                      : r->Positive("max_memory");
    }
    limits.max_steps = r->Positive("max_steps", limits.max_steps);
    limits.max_flops = r->Positive("max_flops", limits.max_flops);
  }
  if (options.max_memory_bytes > 0) limits.max_memory_bytes = options.max_memory_bytes;
  if (options.max_steps > 0) limits.max_steps = options.max_steps;
  limits.estimate_only = options.estimate_only;
  return limits;
}

void CheckResources(const ResourceEstimate& e, const ResourceLimits& limits, const std::string& job, bool complete) {
  std::vector<std::string> problems;
  std::string where;
  const double memory = e.memory_bytes();
  if (memory > limits.max_memory_bytes) {
    std::vector<ResourceEstimate::Allocation> parts = e.allocations;
    std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.bytes > b.bytes; });
    where = parts.front().where;
    std::string detail;
    for (size_t i = 0; i < std::min<size_t>(parts.size(), 3); ++i) {
      detail += (i ? ", " : "") + parts[i].what + " " + FormatBytes(parts[i].bytes);
    }
    problems.push_back("about " + FormatBytes(memory) + " of memory (" + detail + "), above the limit of " +
                       FormatBytes(limits.max_memory_bytes) + " (raise it with --max-memory or [resources] max_memory)");
  }
  if (e.steps > limits.max_steps) {
    if (where.empty()) where = e.steps_where;
    problems.push_back(FormatNumber(e.steps, 3) + " integration steps, above the limit of " +
                       FormatNumber(limits.max_steps, 3) + " (raise it with --max-steps or [resources] max_steps)");
  }
  if (e.flops > limits.max_flops) {
    if (where.empty()) where = e.flops_where;
    problems.push_back(FormatNumber(e.flops, 3) + " floating-point operations of dense algebra" +
                       (e.flops_what.empty() ? std::string() : " (" + e.flops_what + ")") + ", above the limit of " +
                       FormatNumber(limits.max_flops, 3) + " (raise it with [resources] max_flops)");
  }
  if (problems.empty()) {
    if (limits.estimate_only && complete) {
      *limits.estimate_only = e;
      throw ResourcesEstimated{};
    }
    return;
  }
  std::string text = (where.empty() ? job : where) + ": the job would need ";
  for (size_t i = 0; i < problems.size(); ++i) text += (i ? "; and " : "") + problems[i];
  throw InputError(text + ". Nothing was run.");
}

nlohmann::json ResourceJson(const ResourceEstimate& e, const ResourceLimits& limits) {
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& a : e.allocations) parts.push_back({{"what", a.what}, {"bytes", a.bytes}});
  return {{"estimated_memory_bytes", e.memory_bytes()},
          {"estimated_steps", e.steps},
          {"estimated_flops", e.flops},
          {"largest_allocations", parts},
          {"max_memory_bytes", limits.max_memory_bytes},
          {"max_steps", limits.max_steps},
          {"max_flops", limits.max_flops}};
}

}  // namespace derrick::app
