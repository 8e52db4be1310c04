#include "support/output_directory.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "derrick/input_error.h"
#include "support/interrupt_cleanup.h"
#include "support/embedding.h"
#include "support/output_manifest.h"

namespace derrick::app {
namespace fs = std::filesystem;

namespace {

// Resolves symlinks and "..", so that `out/../examples` and `examples` compare equal. Components
// that do not exist yet are kept lexically.
fs::path ComparablePath(const fs::path& p) {
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : canonical;
}

// True if `inner` is `outer` or lies below it, compared component by component so that
// "out/job.toml" is not mistaken to be inside "out/job".
bool IsSameOrInside(const fs::path& outer, const fs::path& inner) {
  auto [outer_end, inner_it] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
  // A trailing empty component ("dir/") matches anything.
  return outer_end == outer.end() || (std::next(outer_end) == outer.end() && outer_end->empty());
}

}  // namespace

fs::path UniqueSiblingPath(const fs::path& path, std::string_view tag) {
  // The pid separates concurrent processes, the counter separates objects of one process.
  static std::atomic<unsigned long> counter{0};
  const unsigned long n = counter.fetch_add(1);
  // Appended piece by piece: `"." + std::string(...)` trips GCC 12's false -Wrestrict at -O3.
  std::string name = path.filename().string();
  name += '.';
  name += tag;
  name += '-';
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(n);
  return path.parent_path() / name;
}

fs::path OutputDirectory::Normalised(const fs::path& final_dir) {
  if (final_dir.empty()) throw InputError("output directory: the path is empty");
  fs::path normal = fs::absolute(final_dir).lexically_normal();
  // "out/job/" has an empty file name; its staging sibling must be "out/job.partial-...".
  if (!normal.has_filename()) normal = normal.parent_path();
  // A symbolic link as --out: the folder it points to is the output (the link stays a link; the
  // commit's rename replaced it by a folder and left the target empty), and a link to nothing is
  // refused before the job runs (it failed after the run, exit 1).
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(normal, ec))) {
    const fs::file_status target = fs::status(normal, ec);
    if (!fs::exists(target)) {
      throw InputError("output directory '" + final_dir.string() + "' is a symbolic link to '" +
                       fs::read_symlink(normal, ec).string() + "', which does not exist: create that folder or choose another --out");
    }
    if (fs::is_directory(target)) normal = fs::canonical(normal);
  }
  if (normal == normal.root_path()) {
    throw InputError("output directory '" + final_dir.string() + "': refusing to use a filesystem root");
  }
  return normal;
}

void OutputDirectory::Check(const fs::path& final_dir, const std::vector<NamedInput>& input_paths) {
  CheckFinalDirectory(Normalised(final_dir), input_paths);
}

OutputDirectory::OutputDirectory(fs::path final_dir, std::vector<NamedInput> input_paths, PlotFormats plot_formats)
    : final_dir_(Normalised(final_dir)), input_paths_(std::move(input_paths)), plot_formats_(plot_formats) {
  // Checked before the job runs, so a bad --out fails in milliseconds rather than after the job.
  CheckFinalDirectory(final_dir_, input_paths_);

  staging_dir_ = UniqueSiblingPath(final_dir_, "partial");
  RegisterForCleanup(staging_dir_);  // before it exists: a signal from here on removes it
  try {
    // The folders about to be created for --out, deepest first: a job that fails before Commit()
    // removes them again (if still empty), so bad input leaves no trace (DESIGN.md §6).
    for (fs::path p = final_dir_.parent_path(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
      created_parents_.push_back(p);
      if (p == p.parent_path()) break;
    }
    fs::create_directories(final_dir_.parent_path());
    RemoveStaleSiblings(final_dir_, std::string(kMarkerFileName).c_str());
    // A leftover with our own pid belongs to a dead process (pids are reused), so it is garbage.
    std::error_code ignored;
    fs::remove_all(staging_dir_, ignored);
    fs::create_directory(staging_dir_);
    WriteOutputManifest(staging_dir_, std::string(kMarkerFileName), {});
  } catch (const std::exception& e) {
    // A read-only folder, /proc, a full disk: the user's --out cannot be written, which is bad
    // input (exit 2), said with the path the user gave rather than the staging folder's.
    RemoveStaging();
    std::string cause = e.what();
    if (const auto* fe = dynamic_cast<const fs::filesystem_error*>(&e)) cause = fe->code().message();
    throw InputError("output directory '" + final_dir.string() + "' cannot be written (" + cause +
                     "); choose a writable --out");
  }
}

OutputDirectory::~OutputDirectory() {
  pending_plots_.clear();  // Kills the renders still running, before their directory goes.
  if (!committed_) RemoveStaging();
}

OutputDirectory::OutputDirectory(OutputDirectory&& other) noexcept
    : final_dir_(std::move(other.final_dir_)),
      staging_dir_(std::exchange(other.staging_dir_, {})),
      input_paths_(std::move(other.input_paths_)),
      created_parents_(std::exchange(other.created_parents_, {})),
      committed_(std::exchange(other.committed_, true)),
      plot_formats_(other.plot_formats_),
      pending_plots_(std::move(other.pending_plots_)),
      plot_files_(std::move(other.plot_files_)) {
  other.pending_plots_.clear();
}

OutputDirectory& OutputDirectory::operator=(OutputDirectory&& other) noexcept {
  if (this != &other) {
    pending_plots_.clear();
    if (!committed_) RemoveStaging();
    final_dir_ = std::move(other.final_dir_);
    staging_dir_ = std::exchange(other.staging_dir_, {});
    input_paths_ = std::move(other.input_paths_);
    created_parents_ = std::exchange(other.created_parents_, {});
    committed_ = std::exchange(other.committed_, true);
    plot_formats_ = other.plot_formats_;
    pending_plots_ = std::move(other.pending_plots_);
    other.pending_plots_.clear();
    plot_files_ = std::move(other.plot_files_);
  }
  return *this;
}

PlotFiles OutputDirectory::Plot(const PlotSpec& spec, std::string_view base) {
  const std::string name(base);
  // PathFor checks the name (the extension cannot make a bad name good).
  const fs::path png = PathFor(name + ".png");
  const fs::path svg = PathFor(name + ".svg");
  ValidatePlotSpec(spec);
  PlotFiles files;
  if (WritesPng(plot_formats_)) files.files.push_back(name + ".png");
  if (WritesSvg(plot_formats_)) files.files.push_back(name + ".svg");
  if (files.files.empty()) return files;
  ThrowIfStopRequested();  // a stop point of an embedded job (support/embedding.h)

  // gnuplot is single-threaded and CPU-bound: more renders than cores would only share them.
  const std::size_t max_in_flight = std::max(2u, std::thread::hardware_concurrency());
  while (pending_plots_.size() >= max_in_flight) {
    PendingPlot oldest = std::move(pending_plots_.front());
    pending_plots_.erase(pending_plots_.begin());
    oldest.Wait();
  }
  pending_plots_.push_back(StartPlot(spec, WritesPng(plot_formats_) ? png : fs::path(),
                                     WritesSvg(plot_formats_) ? svg : fs::path()));
  plot_files_.insert(plot_files_.end(), files.files.begin(), files.files.end());
  return files;
}

void OutputDirectory::WaitForPlots() {
  try {
    for (PendingPlot& plot : pending_plots_) {
      ThrowIfStopRequested();  // an embedded job stops between renders (the destructor kills the rest)
      plot.Wait();
    }
  } catch (...) {
    pending_plots_.clear();
    throw;
  }
  pending_plots_.clear();
}

void OutputDirectory::RemoveStaging() noexcept {
  if (staging_dir_.empty()) return;
  std::error_code ignored;  // Cleanup runs during unwinding; it must not throw.
  fs::remove_all(staging_dir_, ignored);
  UnregisterForCleanup(staging_dir_);
  for (const fs::path& p : created_parents_) {
    if (!fs::is_empty(p, ignored) || ignored) break;  // a file of someone else's now lives there
    fs::remove(p, ignored);
  }
  created_parents_.clear();
}

void OutputDirectory::CheckFinalDirectory(const fs::path& final_dir, const std::vector<NamedInput>& input_paths) {
  const fs::path final_comparable = ComparablePath(final_dir);
  for (const NamedInput& input : input_paths) {
    if (input.path.empty()) continue;
    if (IsSameOrInside(final_comparable, ComparablePath(input.path))) {
      throw InputError((input.where.empty() ? std::string() : input.where + ": ") + "the input '" + input.path.string() +
                       "' lies inside the output directory '" + final_dir.string() +
                       "'; writing it would destroy the input. Choose another --out.");
    }
  }
  std::error_code ec;
  const fs::file_status status = fs::status(final_dir, ec);
  if (!fs::exists(status)) return;
  if (!fs::is_directory(status)) {
    throw InputError("output directory '" + final_dir.string() +
                     "' exists and is not a directory. Choose another --out.");
  }
  const bool empty = fs::is_empty(final_dir, ec) && !ec;
  if (!empty && !fs::exists(final_dir / kMarkerFileName)) {
    throw InputError("output directory '" + final_dir.string() +
                     "' exists, is not empty and was not written by derrick (no " +
                     std::string(kMarkerFileName) +
                     "); refusing to replace it. Remove it or choose another --out.");
  }
}

fs::path OutputDirectory::PathFor(std::string_view file_name) const {
  if (committed_) throw std::logic_error("OutputDirectory::PathFor called after Commit()");
  const bool bad = file_name.empty() || file_name == "." || file_name == kMarkerFileName ||
                   file_name.find_first_of(std::string_view("/\\\0", 3)) != std::string_view::npos ||
                   file_name.find("..") != std::string_view::npos;
  if (bad) {
    throw InputError("output file name '" + std::string(file_name) +
                     "' is not a plain file name (no '/', '\\', '..')");
  }
  return staging_dir_ / fs::path(file_name);
}

void OutputDirectory::Commit() {
  if (committed_) throw std::logic_error("OutputDirectory::Commit called twice");
  WaitForPlots();
  // The last stop point of an embedded job (support/embedding.h): stopped, it leaves nothing.
  ThrowIfStopRequested();
  // Again, because the directory may have appeared or changed while the job ran.
  CheckFinalDirectory(final_dir_, input_paths_);
  const std::string marker(kMarkerFileName);
  const std::set<std::string> written = EntryNames(staging_dir_, marker);
  WriteOutputManifest(staging_dir_, marker, written);

  if (!fs::exists(fs::symlink_status(final_dir_))) {
    fs::rename(staging_dir_, final_dir_);
    committed_ = true;
    UnregisterForCleanup(staging_dir_);
    return;
  }
  // Only what derrick wrote may be replaced: everything else in the folder (a user's notes, an
  // older run's extra files that this run does not write are derrick's and go) is carried into the
  // new folder by hard links before the swap, so the old folder keeps it until the swap is done.
  const std::set<std::string> derricks = ReadOutputManifest(final_dir_, marker).value_or(std::set<std::string>{});
  for (const std::string& name : EntryNames(final_dir_, marker)) {
    if (derricks.count(name)) continue;
    if (written.count(name)) {
      throw InputError("output directory '" + final_dir_.string() + "' holds '" + name +
                       "', which derrick did not write (it is not in " + marker +
                       "), and this run would replace it. Move it or choose another --out.");
    }
    LinkTree(final_dir_ / name, staging_dir_ / name);
  }
#if defined(RENAME_EXCHANGE)
  // Linux: swap the two directories in one step, so the final path never disappears.
  if (::renameat2(AT_FDCWD, staging_dir_.c_str(), AT_FDCWD, final_dir_.c_str(), RENAME_EXCHANGE) == 0) {
    committed_ = true;
    RemoveStaging();  // Now holds the previous output.
    return;
  }
  if (errno == EPERM || errno == EACCES || errno == EROFS || errno == EBUSY) {
    // The folder (or the one above it) may not be changed (chattr +i, a read-only mount): the
    // user's --out, bad input like an unwritable one, not a failed job.
    throw InputError("output directory '" + final_dir_.string() + "' cannot be replaced (" +
                     std::error_code(errno, std::generic_category()).message() +
                     "); choose a writable --out. Nothing was written.");
  }
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
    throw fs::filesystem_error("cannot replace output directory", staging_dir_, final_dir_,
                               std::error_code(errno, std::generic_category()));
  }
#endif
  // Portable fallback (or a filesystem without RENAME_EXCHANGE): move the old directory aside,
  // move the new one in, and put the old one back if that fails.
  const fs::path old_dir = UniqueSiblingPath(final_dir_, "old");
  RegisterForCleanup(old_dir);
  fs::rename(final_dir_, old_dir);
  try {
    fs::rename(staging_dir_, final_dir_);
  } catch (...) {
    std::error_code ignored;
    fs::rename(old_dir, final_dir_, ignored);
    UnregisterForCleanup(old_dir);
    throw;
  }
  committed_ = true;
  UnregisterForCleanup(staging_dir_);
  std::error_code ignored;  // The new output is in place; a leftover old copy is only clutter.
  fs::remove_all(old_dir, ignored);
  UnregisterForCleanup(old_dir);
}

void WriteFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  const fs::path temp = UniqueSiblingPath(path, "tmp");
  try {
    std::ofstream stream(temp, std::ios::binary | std::ios::trunc);
    if (!stream) throw std::runtime_error("cannot create '" + temp.string() + "'");
    write(stream);
    stream.flush();
    if (!stream) throw std::runtime_error("I/O error while writing '" + temp.string() + "'");
    stream.close();
    if (!stream) throw std::runtime_error("I/O error while closing '" + temp.string() + "'");
    fs::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

void WriteTextFileAtomically(const fs::path& path, std::string_view contents) {
  WriteFileAtomically(path, [contents](std::ostream& out) {
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  });
}

}  // namespace derrick::app
