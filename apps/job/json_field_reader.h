#pragma once

#include <cstdint>
#include <limits>

// Reading fields of a JSON file derrick wrote (models.json), with every failure an InputError that
// names the file, the entry and the field: a hand-edited or truncated file gets a located message.

#include <istream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/input_error.h"

namespace derrick::app {

/// Parses a whole JSON file from `in`: one value and nothing after it but white space (a value
/// followed by text was read and the rest ignored). Throws InputError "<path>: not valid JSON: ..."
/// with the parser's message shortened (a 500-digit number was quoted whole).
nlohmann::json ParseJsonFile(std::istream& in, const std::string& path);

class JsonFieldReader {
  template <class T>
  struct IsIntegerVector : std::false_type {};
  template <class U>
  struct IsIntegerVector<std::vector<U>> : std::bool_constant<std::is_integral_v<U> && !std::is_same_v<U, bool>> {};

 public:
  explicit JsonFieldReader(std::string where) : where_(std::move(where)) {}

  const nlohmann::json& Field(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    if (!parent.is_object() || !parent.contains(key)) throw InputError(where_ + ": " + at + " has no \"" + key + "\"");
    return parent.at(key);
  }
  template <class T>
  T Get(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    return As<T>(Field(parent, key, at), at + "." + key);
  }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(where_ + ": " + what); }
  const std::string& where() const { return where_; }

 private:
  // `field` as a T, `label` naming it ("window 1.from_m").
  template <class T>
  T As(const nlohmann::json& field, const std::string& label) const {
    // A list of integers: each element held to the rules of one (nlohmann narrowed 2^40 to 0 and
    // 1.5 to 1 in a list without a word).
    if constexpr (IsIntegerVector<T>::value) {
      if (!field.is_array()) throw InputError(where_ + ": " + label + " has the wrong type");
      T out;
      for (size_t i = 0; i < field.size(); ++i) {
        out.push_back(As<typename T::value_type>(field[i], label + "[" + std::to_string(i) + "]"));
      }
      return out;
    } else {
      // nlohmann converts 1.5 to the int 1 without a word: an integer field must hold an integer.
      if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
        if (field.is_number_float()) throw InputError(where_ + ": " + label + " must be a whole number");
        // ... and one T holds: 1e12 read as an int wrapped to -727379968 before any range check.
        const bool fits = field.is_number_unsigned()
                              ? field.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                              : !field.is_number_integer() ||
                                    (field.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                     field.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max()));
        if (!fits) throw InputError(where_ + ": " + label + " = " + field.dump() + " is out of range");
      }
      try {
        return field.get<T>();
      } catch (const nlohmann::json::exception&) {
        throw InputError(where_ + ": " + label + " has the wrong type");
      }
    }
  }

  std::string where_;
};

}  // namespace derrick::app
