#include "support/summary.h"

#include <chrono>
#include <ctime>

#include "support/output_directory.h"
#include "support/sha256.h"

#ifndef DERRICK_VERSION
#define DERRICK_VERSION "0.1.0"
#endif

namespace derrick::app {

std::string_view DerrickVersion() { return DERRICK_VERSION; }

std::string CurrentUtcTimestamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);  // std::gmtime returns a shared static buffer; gmtime_r is thread-safe.
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

namespace {
nlohmann::json SummaryWithHash(std::string_view job_name, std::string_view subcommand,
                               const std::filesystem::path& job_file, std::string hash) {
  nlohmann::json summary = nlohmann::json::object();
  summary["derrick_version"] = std::string(DerrickVersion());
  summary["job_name"] = std::string(job_name);
  summary["subcommand"] = std::string(subcommand);
  summary["job_file"] = job_file.generic_string();
  summary["job_file_sha256"] = std::move(hash);
  summary["created_utc"] = CurrentUtcTimestamp();
  return summary;
}
}  // namespace

nlohmann::json NewSummary(std::string_view job_name, std::string_view subcommand,
                          const std::filesystem::path& job_file) {
  return SummaryWithHash(job_name, subcommand, job_file, Sha256FileHex(job_file));
}

nlohmann::json NewSummary(std::string_view job_name, std::string_view subcommand,
                          const std::filesystem::path& job_file, std::string_view job_text) {
  return SummaryWithHash(job_name, subcommand, job_file, Sha256Hex(job_text));
}

std::string JsonText(const nlohmann::json& json) {
  return json.dump(2, ' ', /*ensure_ascii=*/false, nlohmann::json::error_handler_t::replace) + "\n";
}

void WriteJson(const nlohmann::json& json, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, JsonText(json));
}

}  // namespace derrick::app
