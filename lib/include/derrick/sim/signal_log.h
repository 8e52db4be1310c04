#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "derrick/input_error.h"

namespace derrick::sim {

/// Logged time series: a time column plus named columns with units, filled with decimation into
/// buffers reserved up front, so Append() never allocates in the step loop (DESIGN.md §4).
class SignalLog final {
 public:
  SignalLog() = default;
  /// `rows` is the capacity; Append beyond it is a programming error and throws std::length_error.
  void Reset(std::vector<std::string> names, std::vector<std::string> units, int64_t rows) {
    names_ = std::move(names);
    units_ = std::move(units);
    time_.clear();
    time_.reserve(rows);
    columns_.assign(names_.size(), {});
    for (auto& c : columns_) c.reserve(rows);
  }

  void Append(double t, const double* values) {
    if (time_.size() == time_.capacity()) throw std::length_error("SignalLog: capacity exceeded");
    time_.push_back(t);
    for (size_t i = 0; i < columns_.size(); ++i) columns_[i].push_back(values[i]);
  }

  size_t rows() const { return time_.size(); }
  size_t columns() const { return columns_.size(); }
  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& column(size_t i) const { return columns_[i]; }
  const std::string& name(size_t i) const { return names_[i]; }
  const std::string& unit(size_t i) const { return units_[i]; }
  const std::vector<std::string>& names() const { return names_; }

  /// Column index by name, or −1.
  int Find(const std::string& name) const {
    for (size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  /// The column called `name`; throws InputError naming the known columns if absent.
  const std::vector<double>& Column(const std::string& name) const {
    const int i = Find(name);
    if (i < 0) {
      std::string known;
      for (const auto& n : names_) known += (known.empty() ? "" : ", ") + n;
      throw InputError("unknown signal '" + name + "' (logged signals: " + known + ")");
    }
    return columns_[i];
  }

 private:
  std::vector<std::string> names_, units_;
  std::vector<double> time_;
  std::vector<std::vector<double>> columns_;
};

}  // namespace derrick::sim
