#pragma once

// The console reporter of the benchmark programs, which also keeps each benchmark's real and CPU
// time per iteration (ns) and its user counters, for the ratios and the JSON the programs write.

#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace derrick::bench {

/// Collects each benchmark's real time per iteration while printing as usual.
class RecordingReporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // The mean of repetitions when there are any, else the single run (ns, the default unit).
    for (const Run& r : runs) {
      const std::string name = r.run_name.str();
      const bool first = r.run_type == Run::RT_Iteration && !ns_.count(name);
      const bool mean = r.run_type == Run::RT_Aggregate && r.aggregate_name == "mean";
      if (first || mean) {
        ns_[name] = r.GetAdjustedRealTime();
        cpu_ns_[name] = r.GetAdjustedCPUTime();
        for (const auto& [key, counter] : r.counters) counters_[name][key] = counter.value;
      }
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        median_ns_[name] = r.GetAdjustedRealTime();
        median_cpu_ns_[name] = r.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> ns_;      ///< real time per iteration
  std::map<std::string, double> cpu_ns_;  ///< CPU time per iteration (less sensitive to a busy machine)
  /// The medians of repetitions, when there are any (robust to a repetition disturbed by other jobs).
  std::map<std::string, double> median_ns_, median_cpu_ns_;
  std::map<std::string, std::map<std::string, double>> counters_;
};

}  // namespace derrick::bench
