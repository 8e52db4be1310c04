#include "job/json_field_reader.h"

#include <cctype>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "derrick/text_excerpt.h"

namespace derrick::app {

nlohmann::json ParseJsonFile(std::istream& in, const std::string& path) {
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // A key given twice in one object: JSON leaves it open and nlohmann keeps the last, so an edited
  // file whose old value stayed further down ran with the old value and no word. Each open
  // object's keys so far, and the key each was opened under (for the message).
  // Each open container: an object's keys so far, and the key it stands under, which for a
  // container inside an array is the array's (every entry of "derrick_models" is under it, not
  // under the previous entry's last key).
  struct Open {
    bool object = false;
    std::set<std::string> keys;
    std::string under;
  };
  std::vector<Open> open;
  std::string last_key;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start || event == Event::array_start) {
      const std::string under = open.empty() ? std::string() : open.back().object ? last_key : open.back().under;
      open.push_back({event == Event::object_start, {}, under});
    } else if ((event == Event::object_end || event == Event::array_end) && !open.empty()) {
      open.pop_back();
    } else if (event == Event::key && !open.empty()) {
      last_key = parsed.get<std::string>();
      if (!open.back().keys.insert(last_key).second) {
        const std::string& parent = open.back().under;
        throw InputError(path + ": the key '" + Excerpt(last_key) + "' appears twice in one object" +
                         (parent.empty() ? std::string() : " (under '" + Excerpt(parent) + "')") +
                         ": give each key once");
      }
    }
    return true;
  };
  try {
    // strict parsing: the whole text must be one JSON value (trailing text is an error).
    return nlohmann::json::parse(text, check, true, false);
  } catch (const nlohmann::json::exception& e) {
    // The parser's text without its "[json.exception.out_of_range.406] " tag.
    std::string what = e.what();
    if (const size_t tag = what.find("] "); what.rfind("[json.exception", 0) == 0 && tag != std::string::npos) {
      what = what.substr(tag + 2);
    }
    throw InputError(path + ": not valid JSON: " + Excerpt(what, 200));
  }
}

}  // namespace derrick::app
