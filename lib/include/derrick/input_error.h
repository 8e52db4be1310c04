#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace derrick {

/// Thrown for bad configuration or bad input data: an unknown key, a wrong type, a nonsensical
/// parameter, a malformed file. The message says what is wrong, where (file, line or row, column or
/// key) and what was expected. The command-line program prints it and exits with code 2 without
/// writing any output (DESIGN.md §5).
class InputError final : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  /// `key`: the job key it is about, dotted ("simulation.dt"), for a caller that ran a job it wrote
  /// itself and must blame the user's key the value came from (the optimizer's stick-slip map).
  InputError(const std::string& message, std::string key) : std::runtime_error(message), key_(std::move(key)) {}
  /// The dotted job key, or empty where the error is not about one key.
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// Thrown when a simulation diverges: a non-finite state or a state above its documented bound.
/// The message names the simulated time and the signal. Residual evaluators catch it and return
/// false to Ceres instead of producing NaN.
class DivergenceError final : public std::runtime_error {
 public:
  DivergenceError(const std::string& message, double time, std::string signal)
      : std::runtime_error(message), time_(time), signal_(std::move(signal)) {}
  double time() const { return time_; }
  const std::string& signal() const { return signal_; }

 private:
  double time_;
  std::string signal_;
};

}  // namespace derrick
