// ParseJsonFile: one JSON value per file, and a key given twice in one object refused with the key
// it stands under (a hand-edited models.json whose old value stayed further down ran with it).

#include "job/json_field_reader.h"

#include <sstream>
#include <string>

#include <catch2/catch.hpp>

namespace derrick::app {
namespace {

nlohmann::json Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseJsonFile(in, "models.json");
}

TEST_CASE("ParseJsonFile: a repeated key named with the key its object stands under, entries of an array under the array",
          "[app][json]") {
  CHECK(Parse(R"({"a": 1, "b": {"a": 2}})")["b"]["a"] == 2);  // the same key in two objects is no repeat
  CHECK_THROWS_WITH(Parse(R"({"a": 1, "a": 2})"), "models.json: the key 'a' appears twice in one object: give each key once");
  CHECK_THROWS_WITH(Parse(R"({"m": {"x": 1, "x": 2}})"), Catch::Contains("the key 'x' appears twice in one object (under 'm')"));
  // The second entry of a list stands under the list, not under the first entry's last key.
  const std::string models = R"({"derrick_models": [{"name": "a", "offset": 0}, {"name": "b", "name": "c"}]})";
  CHECK_THROWS_WITH(Parse(models), Catch::Contains("the key 'name' appears twice in one object (under 'derrick_models')"));
  CHECK_THROWS_WITH(Parse(R"({"m": [[{"k": 1, "k": 2}]]})"), Catch::Contains("(under 'm')"));
  CHECK_THROWS_WITH(Parse(R"({"a": 1} trailing)"), Catch::Contains("models.json: not valid JSON"));
}

}  // namespace
}  // namespace derrick::app
