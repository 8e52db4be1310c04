#include "job/json_field_reader.h"

#include <cctype>
#include <iterator>

#include "derrick/text_excerpt.h"

namespace derrick::app {

nlohmann::json ParseJsonFile(std::istream& in, const std::string& path) {
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  try {
    // strict parsing: the whole text must be one JSON value (trailing text is an error).
    return nlohmann::json::parse(text, nullptr, true, false);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + Excerpt(e.what(), 200));
  }
}

}  // namespace derrick::app
