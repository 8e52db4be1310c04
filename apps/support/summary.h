#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace derrick::app {

/// The derrick version written into every summary.json; set by CMake from project(VERSION).
std::string_view DerrickVersion();

/// Starts the summary.json of a job (DESIGN.md §6) with the fields every subcommand shares:
///
///   {
///     "derrick_version": "0.1.0",
///     "job_name": "stick_slip_adrc",
///     "subcommand": "simulate",
///     "job_file": "examples/simulate/stick_slip_adrc.toml",
///     "job_file_sha256": "9f86d081...",      // of the file's bytes, so a result names its input
///     "created_utc": "2025-01-31T12:00:00Z"
///   }
///
/// The subcommand then adds its own numbers (metrics, tuned parameters, timings). `job_file` is
/// recorded as given, in generic ('/') form. Throws InputError if the job file cannot be read.
nlohmann::json NewSummary(std::string_view job_name, std::string_view subcommand,
                          const std::filesystem::path& job_file);
/// The same for a job whose text is already in memory (read once, or embedded like the demo's):
/// the hash is of `job_text`, and `job_file` need not exist.
nlohmann::json NewSummary(std::string_view job_name, std::string_view subcommand,
                          const std::filesystem::path& job_file, std::string_view job_text);

/// Current UTC time as ISO 8601 with seconds, "2025-01-31T12:00:00Z".
std::string CurrentUtcTimestamp();

/// Writes `json` to `path` atomically, pretty-printed with 2-space indentation and a final newline.
///
/// Warnings about the contents:
///  - Non-finite numbers (NaN, ±inf) become `null`: JSON has no spelling for them, and nlohmann
///    writes null rather than invalid JSON. A reader cannot tell NaN from inf from a missing value,
///    so a subcommand that needs the distinction must store it explicitly (e.g. "diverged": true).
///  - Strings that are not valid UTF-8 (a Latin-1 channel name from a LAS file) would make
///    nlohmann throw; here the invalid bytes are replaced by U+FFFD instead, so a summary is never
///    lost to a label.
/// Throws std::runtime_error on an I/O error.
void WriteJson(const nlohmann::json& json, const std::filesystem::path& path);

/// The text WriteJson writes.
std::string JsonText(const nlohmann::json& json);

}  // namespace derrick::app
