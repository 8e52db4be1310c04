#pragma once

#include <cstdint>
#include <limits>

// Reading fields of a JSON file derrick wrote (models.json), with every failure an InputError that
// names the file, the entry and the field: a hand-edited or truncated file gets a located message.

#include <istream>
#include <string>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "derrick/input_error.h"

namespace derrick::app {

/// Parses a whole JSON file from `in`: one value and nothing after it but white space (a value
/// followed by text was read and the rest ignored). Throws InputError "<path>: not valid JSON: ..."
/// with the parser's message shortened (a 500-digit number was quoted whole).
nlohmann::json ParseJsonFile(std::istream& in, const std::string& path);

class JsonFieldReader {
 public:
  explicit JsonFieldReader(std::string where) : where_(std::move(where)) {}

  const nlohmann::json& Field(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    if (!parent.is_object() || !parent.contains(key)) throw InputError(where_ + ": " + at + " has no \"" + key + "\"");
    return parent.at(key);
  }
  template <class T>
  T Get(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    const nlohmann::json& field = Field(parent, key, at);
    // nlohmann converts 1.5 to the int 1 without a word: an integer field must hold an integer.
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      if (field.is_number_float()) throw InputError(where_ + ": " + at + "." + key + " must be a whole number");
      // ... and one T holds: 1e12 read as an int wrapped to -727379968 before any range check.
      const bool fits = field.is_number_unsigned()
                            ? field.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                            : !field.is_number_integer() ||
                                  (field.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                   field.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max()));
      if (!fits) throw InputError(where_ + ": " + at + "." + key + " = " + field.dump() + " is out of range");
    }
    try {
      return field.get<T>();
    } catch (const nlohmann::json::exception&) {
      throw InputError(where_ + ": " + at + "." + key + " has the wrong type");
    }
  }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(where_ + ": " + what); }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

}  // namespace derrick::app
