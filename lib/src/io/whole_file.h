#pragma once

// Reading a text file whole, as the CSV and LAS importers do before parsing it in memory (so that
// the parsers also run on text that never was a file: ParseCsvDataset, ParseLas, the fuzzers).
// Internal to lib/src/io.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "derrick/input_error.h"

namespace derrick::io::internal {

/// The bytes of the file at `path`. Throws InputError naming it when it cannot be opened or read.
inline std::string ReadWholeFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(source.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError(source + ": cannot open the file (" + std::strerror(errno) + ")");
  std::string text;
  // Reserving the file's size saves the reallocations of growing the string chunk by chunk.
  std::error_code size_error;
  const std::uintmax_t size = std::filesystem::file_size(path, size_error);
  if (!size_error) text.reserve(static_cast<size_t>(size));
  char buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get())) throw InputError(source + ": cannot read the file (" + std::strerror(errno) + ")");
  return text;
}

}  // namespace derrick::io::internal
