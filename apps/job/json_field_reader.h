#pragma once

// Reading fields of a JSON file derrick wrote (models.json), with every failure an InputError that
// names the file, the entry and the field: a hand-edited or truncated file gets a located message.

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "derrick/input_error.h"

namespace derrick::app {

class JsonFieldReader {
 public:
  explicit JsonFieldReader(std::string where) : where_(std::move(where)) {}

  const nlohmann::json& Field(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    if (!parent.is_object() || !parent.contains(key)) throw InputError(where_ + ": " + at + " has no \"" + key + "\"");
    return parent.at(key);
  }
  template <class T>
  T Get(const nlohmann::json& parent, const std::string& key, const std::string& at) const {
    try {
      return Field(parent, key, at).get<T>();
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
