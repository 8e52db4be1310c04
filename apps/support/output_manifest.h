#pragma once

// The list of files derrick wrote into an output folder, kept in the folder's marker file, so a
// rerun replaces those and nothing else (issue 13, item 2: a user's notes.txt next to summary.json
// used to vanish with the rerun).

#include <filesystem>
#include <optional>
#include <set>
#include <string>

namespace derrick::app {

/// The top-level entries (files) derrick wrote into `folder`, from its marker file `marker`.
/// nullopt when there is no marker (the folder is not derrick's). A marker of an older derrick,
/// which kept no list, gives an empty set: nothing in such a folder is known to be derrick's, so
/// nothing in it is replaced.
std::optional<std::set<std::string>> ReadOutputManifest(const std::filesystem::path& folder, const std::string& marker);

/// Writes the marker file of `folder` listing `files` (atomically).
void WriteOutputManifest(const std::filesystem::path& folder, const std::string& marker,
                         const std::set<std::string>& files);

/// The names of the entries directly in `folder`, except `marker`.
std::set<std::string> EntryNames(const std::filesystem::path& folder, const std::string& marker);

/// Makes `to` hold what `from` holds without moving or copying data where the filesystem allows:
/// files (and symlinks, fifos) are hard-linked, folders re-created and filled the same way; a file
/// that cannot be linked is copied. `from` is left as it was, so a crash at any point loses nothing.
void LinkTree(const std::filesystem::path& from, const std::filesystem::path& to);

}  // namespace derrick::app
