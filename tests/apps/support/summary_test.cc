#include "support/summary.h"

#include <cmath>
#include <limits>
#include <cctype>
#include <string>

#include <catch2/catch.hpp>

#include "derrick/input_error.h"
#include "support/sha256.h"
#include "temp_dir.h"

namespace derrick::app {
namespace {

TEST_CASE("NewSummary records version, job, subcommand, job file hash and time", "[app]") {
  testing::TempDir tmp;
  const auto job = tmp.path() / "stick_slip.toml";
  testing::WriteFile(job, "abc");
  const nlohmann::json summary = NewSummary("stick_slip", "simulate", job);

  CHECK(summary.at("derrick_version") == std::string(DerrickVersion()));
  CHECK_FALSE(DerrickVersion().empty());
  CHECK(summary.at("job_name") == "stick_slip");
  CHECK(summary.at("subcommand") == "simulate");
  CHECK(summary.at("job_file") == job.generic_string());
  // SHA-256("abc") from FIPS 180-2: the hash is of the file's bytes.
  CHECK(summary.at("job_file_sha256") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string created = summary.at("created_utc");
  // ISO 8601 "YYYY-MM-DDThh:mm:ssZ" (checked by hand: std::regex trips GCC 12 false warnings).
  const std::string pattern = "dddd-dd-ddTdd:dd:ddZ";
  REQUIRE(created.size() == pattern.size());
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    INFO(created);
    if (pattern[i] == 'd') {
      CHECK(std::isdigit(static_cast<unsigned char>(created[i])));
    } else {
      CHECK(created[i] == pattern[i]);
    }
  }

  CHECK_THROWS_AS(NewSummary("x", "simulate", tmp.path() / "missing.toml"), InputError);
  // From text in memory: the same hash, and the file need not exist.
  CHECK(NewSummary("x", "simulate", tmp.path() / "embedded.toml", "abc").at("job_file_sha256") ==
        summary.at("job_file_sha256"));
}

TEST_CASE("WriteJson pretty-prints and writes non-finite numbers as null", "[app]") {
  testing::TempDir tmp;
  nlohmann::json summary;
  summary["ise"] = 0.125;
  summary["nan"] = std::numeric_limits<double>::quiet_NaN();
  summary["inf"] = std::numeric_limits<double>::infinity();
  summary["history"] = {1.0, -std::numeric_limits<double>::infinity()};
  const auto file = tmp.path() / "summary.json";
  WriteJson(summary, file);

  const std::string text = testing::ReadFile(file);
  CHECK(text.find("\"nan\": null") != std::string::npos);
  CHECK(text.find("\"inf\": null") != std::string::npos);
  CHECK(text.find("\n  \"ise\": 0.125") != std::string::npos);  // Two-space indentation.
  CHECK(text.back() == '\n');
  const nlohmann::json back = nlohmann::json::parse(text);  // Valid JSON, despite the NaN.
  CHECK(back.at("nan").is_null());
  CHECK(back.at("history").at(1).is_null());
  CHECK(back.at("ise") == 0.125);
  CHECK(testing::Entries(tmp.path()) == std::vector<std::string>{"summary.json"});
}

TEST_CASE("WriteJson survives a label that is not UTF-8", "[app]") {
  nlohmann::json summary;
  summary["channel"] = std::string("WOB \xB0", 5);  // Latin-1 degree sign.
  std::string text;
  REQUIRE_NOTHROW(text = JsonText(summary));
  CHECK(text.find("\"WOB \xEF\xBF\xBD\"") != std::string::npos);  // U+FFFD replacement character.
}

}  // namespace
}  // namespace derrick::app
