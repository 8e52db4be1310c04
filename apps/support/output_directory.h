#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string_view>
#include <vector>

namespace derrick::app {

/// The output directory of one job, written all-or-nothing (DESIGN.md §5: "writes nothing partial").
///
/// Every file of a job is written into a staging directory next to the final one,
/// `<parent>/<name>.partial-<pid>-<n>`. `Commit()` moves the staging directory into place in one
/// rename. If the object is destroyed without `Commit()` (an exception unwound the stack, the job
/// failed), the staging directory and everything in it is removed. A reader therefore sees either
/// the previous complete output, or the new complete output, never a mixture.
///
/// Typical use in a subcommand:
///
///   OutputDirectory out(options.out_dir, {options.job_file});   // throws InputError early
///   WriteCsv(out.PathFor("response.csv"), columns);
///   RenderPlot(spec, out.PathFor("response.png"), out.PathFor("response.svg"));
///   WriteJson(summary, out.PathFor("summary.json"));
///   out.Commit();                                                // last statement of the job
///
/// Replacing an existing directory. If the final directory exists, Commit() replaces it (the old
/// one is swapped out atomically and then removed). Because that deletes a whole directory tree,
/// it is only done when the existing directory is empty or was itself written by OutputDirectory:
/// each committed directory holds a marker file `.derrick-output`. `--out ~` or `--out .` by
/// mistake is refused with InputError instead of deleting the user's files.
///
/// Input files are never overwritten: the constructor and Commit() throw InputError when the final
/// directory equals one of `input_paths` or contains one of them (e.g. `--out examples` for
/// `examples/job.toml`), since replacing the directory would delete the input.
///
/// The parent of the final directory is created if missing (it is not removed again). A process
/// killed with SIGKILL cannot run the destructor and leaves its `*.partial-<pid>-<n>` directory
/// behind; it never leaves a half-written final directory.
///
/// Not thread-safe; one object per job. Movable, not copyable.
class OutputDirectory final {
 public:
  /// Name of the marker file written into every staging directory (see above).
  static constexpr std::string_view kMarkerFileName = ".derrick-output";

  /// Creates the staging directory. Throws InputError if `final_dir` exists and is not a
  /// directory, would contain an input file, or exists and may not be replaced; throws
  /// std::filesystem::filesystem_error if the staging directory cannot be created.
  explicit OutputDirectory(std::filesystem::path final_dir,
                           std::vector<std::filesystem::path> input_paths = {});
  ~OutputDirectory();

  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;
  OutputDirectory(OutputDirectory&& other) noexcept;
  OutputDirectory& operator=(OutputDirectory&& other) noexcept;

  /// Path of `file_name` inside the staging directory. `file_name` is a plain file name: it must
  /// be non-empty and contain no '/', '\\', NUL or "..", and must not be "." or the marker name;
  /// otherwise InputError (file names may be built from job-file strings). Throws
  /// std::logic_error after Commit().
  std::filesystem::path PathFor(std::string_view file_name) const;

  /// Moves the staging directory to the final directory, replacing an existing one (see the class
  /// comment). Throws InputError if the final directory would contain an input file or may not be
  /// replaced, std::filesystem::filesystem_error if a rename fails (the staging directory is then
  /// still removed by the destructor), std::logic_error if called twice.
  void Commit();

  bool committed() const { return committed_; }
  /// Absolute, normalised final directory.
  const std::filesystem::path& final_dir() const { return final_dir_; }
  /// Where files are written before Commit().
  const std::filesystem::path& staging_dir() const { return staging_dir_; }

 private:
  void CheckFinalDirectory() const;
  void RemoveStaging() noexcept;

  std::filesystem::path final_dir_;
  std::filesystem::path staging_dir_;
  std::vector<std::filesystem::path> input_paths_;
  bool committed_ = false;
};

/// Writes `contents` to `path` atomically: into a temporary file in the same directory
/// (`<path>.tmp-<pid>-<n>`) which is then renamed onto `path`. Readers see the old file or the
/// new one, never a truncated one. Throws std::runtime_error on an I/O error (the temporary file
/// is removed). Does not fsync: this protects against crashes of derrick, not of the machine.
void WriteTextFileAtomically(const std::filesystem::path& path, std::string_view contents);

/// As WriteTextFileAtomically, for output produced by streaming into `write` (large CSV files are
/// not built in memory first). If `write` throws, the temporary file is removed and the exception
/// propagates; `path` is untouched.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write);

/// A name for a temporary sibling of `path` that is unique within this process and across
/// processes: `<path>.<tag>-<pid>-<n>`.
std::filesystem::path UniqueSiblingPath(const std::filesystem::path& path, std::string_view tag);

}  // namespace derrick::app
