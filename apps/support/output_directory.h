#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "support/plot.h"

namespace derrick::app {

/// A file a job reads, and where the job named it ("file:line:col: [table.key]", or empty for the
/// job file itself), so that refusing an --out that contains it can point at the key.
struct NamedInput {
  NamedInput(std::filesystem::path p, std::string w = {}) : path(std::move(p)), where(std::move(w)) {}  // NOLINT
  std::filesystem::path path;
  std::string where;
};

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
///   OutputDirectory out(options.out_dir, {options.job_file}, options.plots);  // throws InputError early
///   WriteCsv(out.PathFor("response.csv"), columns);
///   const PlotFiles response = out.Plot(spec, "response");  // starts gnuplot, returns at once
///   report.Image(spec.title, response);                      // links nothing under --plots none
///   summary["plots"] = out.plot_files();                     // the image files, as written
///   WriteJson(summary, out.PathFor("summary.json"));
///   out.Commit();                                            // waits for the figures; last statement
///
/// Figures. Plot() writes a figure in the formats given to the constructor (`--plots png|svg|all|
/// none`) and returns the file names it will write, so summary.json and report.md can name them
/// before the images exist. The rendering runs in gnuplot child processes while the job goes on
/// (a few at a time: Plot() waits for the oldest one when as many as the machine has cores are
/// running). Commit() first waits for every figure; if one fails, Commit() throws and the job
/// leaves nothing, as for any other failure. Destroying the object without Commit() kills the
/// renders still running.
///
/// Replacing an existing directory. If the final directory exists, Commit() replaces it (the old
/// one is swapped out atomically and then removed), but only when it is empty or was itself
/// written by OutputDirectory: each committed directory holds a marker file `.derrick-output`
/// that lists the files derrick wrote there (the manifest, output_manifest.h). Only those are
/// replaced: every other entry (a user's notes, a folder of their own) is carried into the new
/// directory by hard links before the swap, and a new file whose name is one of them makes Commit()
/// throw InputError. `--out ~` or `--out .` by mistake is refused with InputError.
///
/// Input files are never overwritten: the constructor and Commit() throw InputError when the final
/// directory equals one of `input_paths` or contains one of them (e.g. `--out examples` for
/// `examples/job.toml`), since replacing the directory would delete the input.
///
/// The parent of the final directory is created if missing; the folders created for it are removed
/// again, when empty, by a job that ends without Commit(). The staging
/// directory is registered for removal on SIGINT/SIGTERM/SIGHUP (interrupt_cleanup.h). A process
/// killed with SIGKILL leaves its `*.partial-<pid>-<n>` directory behind, never a half-written final
/// one; the next OutputDirectory for the same place removes it once that pid is dead.
///
/// Not thread-safe; one object per job. Movable, not copyable.
class OutputDirectory final {
 public:
  /// Name of the marker file written into every staging directory (see above).
  static constexpr std::string_view kMarkerFileName = ".derrick-output";

  /// Creates the staging directory. Throws InputError if `final_dir` exists and is not a
  /// directory, would contain an input file, or exists and may not be replaced; throws
  /// std::filesystem::filesystem_error if the staging directory cannot be created.
  /// `plot_formats` is what Plot() writes (the --plots option).
  explicit OutputDirectory(std::filesystem::path final_dir,
                           std::vector<NamedInput> input_paths = {},
                           PlotFormats plot_formats = PlotFormats::kPng);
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

  /// Starts rendering `spec` as "<base>.png" and/or "<base>.svg" in the staging directory, as the
  /// plot formats say, and returns their names (none under kNone, where no gnuplot runs). `base` is
  /// a plain file name without extension (InputError otherwise, as PathFor). Throws
  /// std::invalid_argument for a malformed spec (under every format, see ValidatePlotSpec),
  /// std::runtime_error if gnuplot cannot be started, or if an earlier figure that Plot() had to
  /// wait for failed. A later figure with the same `base` replaces the earlier one.
  PlotFiles Plot(const PlotSpec& spec, std::string_view base);

  /// Waits for every figure started by Plot(). Throws the first failure (std::runtime_error, with
  /// gnuplot's message); the remaining renders are then killed and their files removed. Commit()
  /// calls it; a job may call it earlier.
  void WaitForPlots();

  /// Every image file Plot() has written or is writing, in call order: summary.json's "plots".
  const std::vector<std::string>& plot_files() const { return plot_files_; }
  PlotFormats plot_formats() const { return plot_formats_; }

  /// Waits for the figures (WaitForPlots), then, unless an embedder asked the job to stop
  /// (StopRequested, support/embedding.h: nothing is committed), moves the staging directory to the final
  /// directory, replacing an existing one (see the class comment). Throws InputError if the final directory would contain an input file or may not be
  /// replaced, std::filesystem::filesystem_error if a rename fails (the staging directory is then
  /// still removed by the destructor), std::logic_error if called twice.
  void Commit();

  bool committed() const { return committed_; }
  /// Absolute, normalised final directory.
  const std::filesystem::path& final_dir() const { return final_dir_; }
  /// Where files are written before Commit().
  const std::filesystem::path& staging_dir() const { return staging_dir_; }

 /// The constructor's checks of `final_dir` (InputError as above) without creating anything: for
  /// a job that must run before it knows it will write, and should still refuse a bad --out first.
  static void Check(const std::filesystem::path& final_dir, const std::vector<NamedInput>& input_paths);

 private:
  static std::filesystem::path Normalised(const std::filesystem::path& final_dir);
  static void CheckFinalDirectory(const std::filesystem::path& final_dir,
                                  const std::vector<NamedInput>& input_paths);
  void RemoveStaging() noexcept;

  std::filesystem::path final_dir_;
  std::filesystem::path staging_dir_;
  std::vector<NamedInput> input_paths_;
  std::vector<std::filesystem::path> created_parents_;  ///< made for final_dir_, deepest first
  bool committed_ = false;
  PlotFormats plot_formats_ = PlotFormats::kPng;
  std::vector<PendingPlot> pending_plots_;  ///< Oldest first.
  std::vector<std::string> plot_files_;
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
