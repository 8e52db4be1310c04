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
  std::vector<std::set<std::string>> seen;
  std::vector<std::string> opened_under;
  std::string last_key;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      seen.emplace_back();
      opened_under.push_back(last_key);
    } else if (event == Event::object_end && !seen.empty()) {
      seen.pop_back();
      opened_under.pop_back();
    } else if (event == Event::key && !seen.empty()) {
      last_key = parsed.get<std::string>();
      if (!seen.back().insert(last_key).second) {
        const std::string& parent = opened_under.back();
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
    throw InputError(path + ": not valid JSON: " + Excerpt(e.what(), 200));
  }
}

}  // namespace derrick::app
