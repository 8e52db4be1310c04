#include "support/output_manifest.h"

#include <fstream>
#include <sstream>
#include <system_error>

#include "support/output_directory.h"

namespace derrick::app {
namespace fs = std::filesystem;

namespace {
constexpr const char* kHeader =
    "Written by derrick. A later run into this folder replaces the files listed below and nothing else.";
}

std::optional<std::set<std::string>> ReadOutputManifest(const fs::path& folder, const std::string& marker) {
  std::ifstream in(folder / marker);
  if (!in) return std::nullopt;
  std::set<std::string> files;
  std::string line;
  std::getline(in, line);  // the header (an older derrick wrote only a header)
  while (std::getline(in, line)) {
    // Only plain names: a hand-edited marker cannot make a rerun delete outside the folder.
    if (line.empty() || line == "." || line == ".." || line == marker || line.find('/') != std::string::npos) continue;
    files.insert(line);
  }
  return files;
}

void WriteOutputManifest(const fs::path& folder, const std::string& marker, const std::set<std::string>& files) {
  std::string text = std::string(kHeader) + "\n";
  for (const std::string& f : files) text += f + "\n";
  WriteTextFileAtomically(folder / marker, text);
}

std::set<std::string> EntryNames(const fs::path& folder, const std::string& marker) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name != marker) names.insert(name);
  }
  return names;
}

void LinkTree(const fs::path& from, const fs::path& to) {
  const fs::file_status status = fs::symlink_status(from);
  if (fs::is_directory(status)) {
    fs::create_directory(to, from);  // with from's permissions
    for (const auto& entry : fs::directory_iterator(from)) LinkTree(entry.path(), to / entry.path().filename());
    return;
  }
  std::error_code ec;
  fs::create_hard_link(from, to, ec);
  if (!ec) return;
  if (fs::is_symlink(status)) {
    fs::copy_symlink(from, to);
  } else {
    fs::copy_file(from, to);
  }
}

}  // namespace derrick::app
