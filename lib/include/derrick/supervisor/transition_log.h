#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

namespace derrick::supervisor {

/// One state change of a supervisory state machine: when, from where, to where, and why.
/// `cause` names the condition that fired ("dead-man released", "reached TTS", ...). It points at
/// static storage (a string literal inside the machine), so a record never owns memory.
template <typename State>
struct Transition {
  double time;            ///< s, the `t` passed to Step()
  State from;
  State to;
  std::string_view cause;
};

/// A bounded, preallocated record of transitions, so a state machine can log from its step loop
/// without allocating (DESIGN.md §4). The simulate app copies entries() into summary.json, using
/// the machine's ToString(State) for `from` and `to`.
///
/// When the log is full, further transitions are counted in dropped() but not stored: the first
/// `capacity` transitions of a run are the ones that explain it. Size the capacity for the scenario
/// (a few per joystick stroke is typical) and check dropped() == 0 in reports.
///
///   TransitionLog<JoystickState> log(256);
///   log.Record(t, JoystickState::kMiddle, JoystickState::kForward, "forward contact closed");
///   for (const auto& e : log.entries()) json.push_back({e.time, ToString(e.from), ToString(e.to), e.cause});
template <typename State>
class TransitionLog final {
 public:
  explicit TransitionLog(std::size_t capacity = kDefaultCapacity) : capacity_(capacity) { entries_.reserve(capacity); }

  /// Appends one transition; `cause` must outlive the log (pass a string literal).
  void Record(double time, State from, State to, std::string_view cause) {
    if (entries_.size() < capacity_) {
      entries_.push_back(Transition<State>{time, from, to, cause});
    } else {
      ++dropped_;
    }
  }

  const std::vector<Transition<State>>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }
  std::size_t capacity() const { return capacity_; }
  /// Transitions that happened after the log filled up.
  std::size_t dropped() const { return dropped_; }
  bool empty() const { return entries_.empty(); }
  const Transition<State>& back() const { return entries_.back(); }

  /// Forgets every entry; keeps the reserved storage.
  void Clear() {
    entries_.clear();
    dropped_ = 0;
  }

  static constexpr std::size_t kDefaultCapacity = 1024;

 private:
  std::size_t capacity_;
  std::vector<Transition<State>> entries_;
  std::size_t dropped_ = 0;
};

}  // namespace derrick::supervisor
