// The common part of the job-file fuzz targets (fuzz/<subcommand>_job_fuzz.cc): the fuzzer's bytes
// are a job file (JobFile::Parse), read the way the subcommand reads it before it runs (its spec,
// validated, and JobFile::CheckAllKeysUsed), but never run: no simulation, no solver, no output.
// An InputError is the expected answer to a bad job; a crash, a sanitizer report, any other
// exception (libFuzzer reports it as a deadly signal) or a hang is a bug.
//
// The job is parsed as if it were the file tests/job_corpus/fuzz_job.toml (DERRICK_FUZZ_JOB_DIR),
// so that the relative data paths of the seed corpus (data/one_row.csv, ...) name the corpus's own
// small malformed data files: the data readers are reached through the job, as a user reaches them.
// A job that names a file under /dev, /proc or /sys is skipped (reading /dev/zero or /dev/stdin
// would hang the harness, not derrick's parsers).
//
// Debian 12's toml++ 3.3.0 reaches TOML_UNREACHABLE (undefined behaviour, reported by UBSan) on
// many non-ASCII characters, e.g. the two bytes "\xd0\x94" ('Д') anywhere a key may start;
// upstream marzer/tomlplusplus#190 and #295, fixed by PR #305. Every target finds it within
// seconds, which hides whatever else it could find: run with libFuzzer's -only_ascii=1 to fuzz past
// it (and never call a target clean on an -only_ascii run alone).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include "derrick/input_error.h"
#include "job/job_table.h"

#ifndef DERRICK_FUZZ_JOB_DIR
#define DERRICK_FUZZ_JOB_DIR "."
#endif

namespace derrick::fuzz {

inline bool NamesSpecialFile(std::string_view text) {
  for (std::string_view dir : {"/dev", "/proc", "/sys"}) {
    if (text.find(dir) != std::string_view::npos) return true;
  }
  return false;
}

/// Parses the bytes as a job file and hands it to `read`; swallows InputError only.
template <class Read>
int FuzzJob(const uint8_t* data, size_t size, Read&& read) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (NamesSpecialFile(text)) return 0;
  try {
    const app::JobFile job =
        app::JobFile::Parse(text, std::filesystem::path(DERRICK_FUZZ_JOB_DIR) / "fuzz_job.toml");
    read(job);
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace derrick::fuzz
