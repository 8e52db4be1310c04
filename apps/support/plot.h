#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace derrick::app {

/// Which y axis a series is drawn against. kLower: a panel of its own under the main one, sharing
/// its x axis (a third of the height): for an error or a difference trace, which on a right axis of
/// the same panel would be drawn across the curves it explains.
enum class PlotAxis { kY1, kY2, kLower };

/// A series' colour. kAuto takes the palette colour of the series' index in the figure (the
/// palette is Matplotlib's "tab10" order, blue first); the others pin it, so that one quantity (a
/// model, the "before" of a tuning, a limit) keeps its colour across figures whatever else each
/// figure draws. kOlive, kGrey and kBlack are outside the automatic cycle: for marks and limits that
/// must not take a curve's colour.
enum class PlotColour { kAuto, kBlue, kRed, kGreen, kOrange, kPurple, kBrown, kPink, kCyan, kOlive, kGrey, kBlack };

/// The marker of a "points" or "linespoints" series. Open markers let a denser series under them show.
enum class PlotMarker { kDot, kCircle, kSquare, kTriangle, kDiamond, kFilledDiamond, kCross, kPlus };

/// One curve of a plot. `x` and `y` have the same length (std::invalid_argument otherwise).
/// Non-finite values are gaps: the line is broken there.
struct PlotSeries {
  std::string label;             ///< Legend entry; empty = not in the legend.
  std::vector<double> x, y;
  /// A gnuplot plotting style, one of: "lines", "steps" (zero-order hold: a sampled command),
  /// "points", "linespoints", "impulses", "dots", "filledcurves" (the region below the curve,
  /// translucent: a shaded area such as an unsafe region). Anything else is std::invalid_argument, because
  /// the style is pasted into the gnuplot script.
  std::string style = "lines";
  PlotAxis axis = PlotAxis::kY1;
  bool dashed = false;           ///< E.g. for the reference a response is plotted against.
  PlotColour colour = PlotColour::kAuto;
  PlotMarker marker = PlotMarker::kDot;  ///< "points" and "linespoints" only.
  double marker_size = 0.6;      ///< gnuplot's point size (1 = about 7 px); > 0.
  /// Small multiples only (PlotSpec::panel_labels): the panel the series is drawn in, 0 the top one.
  std::size_t panel = 0;
};

/// A whole figure: one panel with up to two y axes, and optionally a lower panel (PlotAxis::kLower).
/// Every y range is padded by 5 % of its span, so a limit drawn at the data's extreme is not hidden
/// by the frame, and its tick labels carry as many digits as the span needs to tell them apart.
struct PlotSpec {
  std::string title;
  std::string x_label;           ///< With the unit, e.g. "time [s]".
  std::string y_label;
  std::string y2_label;          ///< Used only if a series is on PlotAxis::kY2.
  std::vector<PlotSeries> series;
  bool log_x = false;            ///< E.g. frequency responses.
  bool log_y = false;            ///< E.g. cost against iteration. Non-positive values are skipped.
  /// Draw every "lines" series as "steps": for signals that are piecewise constant between
  /// samples (controller outputs, supervisor states), so the plot shows the hold, not a ramp.
  bool steps = false;
  std::string lower_label;       ///< The lower panel's y label, used only if a series is on PlotAxis::kLower.
  /// A fixed range {min, max} of the main panel's left y axis instead of the padded autoscale: for a
  /// signal of known levels (a phase 0, 1, 2), whose constant value would otherwise lie on the frame.
  /// min < max, both finite, min > 0 under log_y (std::invalid_argument otherwise).
  std::optional<std::pair<double, double>> y_range;
  /// A fixed x range {min, max} instead of the data's (a map whose view reaches beyond its limits'
  /// box, so the box's edge is not the frame). Same rules as y_range; it wins over x_ticks' range.
  std::optional<std::pair<double, double>> x_range;
  /// The x axis counts whole things (iterations): ticks at whole numbers only (gnuplot put them at
  /// 0.5, 1.5, ... on a short axis).
  bool x_integer = false;
  /// Ticks at exactly these x values (the observer orders 4, 6, 8, 22, 102 on a log axis, where
  /// gnuplot labelled only 10 and 100). Empty: gnuplot's own.
  std::vector<double> x_ticks;
  /// Text for each of x_ticks, in the same order (the scenarios of a robust tune, one per tick),
  /// written slanted so long names do not overlap. Empty: the tick values themselves. A size other
  /// than x_ticks' is std::invalid_argument.
  std::vector<std::string> x_tick_labels;
  /// Small multiples: one panel per label, stacked top to bottom, sharing the x axis and one y
  /// range over all of them (y_range if given, else the data's, padded), each series drawn in the
  /// panel its `panel` names, the label written right of the panel. For N cases whose curves
  /// would cover each other on one axis (six controllers' tracking errors): compared at one scale,
  /// each visible. Empty: one panel (and the lower one). With panels, every series must be on
  /// PlotAxis::kY1 with panel < the label count, and log_y is refused (std::invalid_argument).
  std::vector<std::string> panel_labels;
  /// Small multiples with a y range (and ticks) of each panel's own instead of one over all: for
  /// shapes whose sizes differ by decades (six controllers' tracking errors), the sizes then said in
  /// the labels (a '\n' in a label starts a second line).
  bool panel_own_y_range = false;
};

/// One value per named thing (a scenario, a compared case) for CategoryFigure, drawn as markers.
struct CategorySeries {
  std::string label;
  std::vector<double> values;  ///< one per name, in the names' order
  PlotColour colour = PlotColour::kAuto;
  PlotMarker marker = PlotMarker::kFilledDiamond;
};

/// A figure of values per named thing, the names under their ticks (x = 1 … n, slanted when long):
/// every scenario's or every case's measure side by side, where a table shows digits. The y axis
/// is logarithmic, a quarter decade beyond the values, when every value is positive and they span
/// a decade or more (ISE from an empty hook to 300 pipes, or from the best controller to the
/// worst); linear otherwise. A non-finite value is no marker (a name the series does not hold).
/// std::invalid_argument if a series has not one value per name.
PlotSpec CategoryFigure(std::string title, std::string x_label, std::string y_label, const std::vector<std::string>& names,
                        const std::vector<CategorySeries>& series);

/// Size of every figure in pixels (the PNG; the SVG has the same size in its own units).
inline constexpr int kPlotWidthPx = 1200;
inline constexpr int kPlotHeightPx = 700;

/// Most points of one line series that are worth drawing in a figure `width_px` wide: a minimum and
/// a maximum for each pixel column, plus the two end points (2402 for 1200 px). A line drawn
/// through the per-column minimum and maximum covers exactly the pixels the full series would, so
/// more points only cost time (gnuplot's, and the SVG's size). See DecimationIndices.
constexpr std::size_t MaxLinePoints(int width_px) { return 2 * static_cast<std::size_t>(width_px) + 2; }

/// Most points of a "points" or "dots" series (a scatter). Its density is what a scatter shows,
/// and a per-column envelope would draw only the edges of the cloud, so scatters keep more.
inline constexpr std::size_t kMaxScatterPoints = 20000;

/// The point budget of series `s` in a figure `width_px` wide: kMaxScatterPoints for the styles
/// "points" and "dots", MaxLinePoints(width_px) for the others.
std::size_t PlotPointBudget(const PlotSeries& s, int width_px = kPlotWidthPx);

/// Which image files a figure is written as: the `--plots png|svg|all|none` option of every
/// subcommand (DESIGN.md §6). kAll writes both; kNone writes no image (and starts no gnuplot).
enum class PlotFormats { kPng, kSvg, kAll, kNone };

/// "png", "svg", "all", "none".
std::string ToString(PlotFormats formats);
/// The inverse of ToString; std::nullopt for anything else (the caller names the option in its error).
std::optional<PlotFormats> ParsePlotFormats(std::string_view text);
inline bool WritesPng(PlotFormats f) { return f == PlotFormats::kPng || f == PlotFormats::kAll; }
inline bool WritesSvg(PlotFormats f) { return f == PlotFormats::kSvg || f == PlotFormats::kAll; }

/// The image files of one figure, as OutputDirectory::Plot writes them under --plots.
struct PlotFiles {
  /// File names, "<base>.png" and/or "<base>.svg" (in that order); empty under PlotFormats::kNone.
  /// What summary.json's "plots" lists.
  std::vector<std::string> files;
  /// The one file report.md links: the PNG if written, else the SVG; empty if no image was written.
  std::string image() const { return files.empty() ? std::string() : files.front(); }
};

/// Throws std::invalid_argument if `spec` cannot be plotted: no series, a length mismatch, an
/// unknown style, a marker size that is not positive, a y_range that is not min < max, or no finite
/// (positive, on a log axis) point at all. StartPlot calls it first;
/// OutputDirectory::Plot calls it under --plots none too, so a job's figures are checked either way.
void ValidatePlotSpec(const PlotSpec& spec);

/// A figure being rendered by a gnuplot child process, as started by StartPlot.
///
///   PendingPlot a = StartPlot(response, dir / "response.png", "");  // returns at once
///   PendingPlot b = StartPlot(error, dir / "error.png", "");        // both render meanwhile
///   ... other work ...
///   a.Wait();  // throws if gnuplot failed; the image is then in place
///   b.Wait();
///
/// Wait() must be called for the image to appear: the child writes a temporary name, which Wait()
/// renames into place after checking the result. Destroying a PendingPlot that was not waited for
/// (an exception unwinds the job) kills the child, reaps it and removes its temporary files, so an
/// abandoned render leaves neither a file nor a zombie. Move-only; not thread-safe.
class PendingPlot final {
 public:
  PendingPlot() = default;
  ~PendingPlot();
  PendingPlot(PendingPlot&& other) noexcept;
  PendingPlot& operator=(PendingPlot&& other) noexcept;
  PendingPlot(const PendingPlot&) = delete;
  PendingPlot& operator=(const PendingPlot&) = delete;

  /// Blocks until gnuplot exits, then moves the image(s) into place. Throws std::runtime_error (with
  /// gnuplot's status and stderr) if gnuplot failed or wrote an empty file; the temporary files are
  /// removed then. Calling it again, or on a default-constructed object, does nothing.
  void Wait();
  /// True until Wait() has run (or the render was abandoned).
  bool pending() const { return pid_ > 0; }

 private:
  friend PendingPlot StartPlot(const PlotSpec&, const std::filesystem::path&, const std::filesystem::path&);
  void Abandon() noexcept;

  int pid_ = -1;
  int stderr_fd_ = -1;  ///< An unlinked temporary file that holds gnuplot's stderr.
  std::string title_;
  std::filesystem::path png_, svg_, png_temp_, svg_temp_;
};

/// Starts rendering `spec` with gnuplot into a PNG (pngcairo) and/or an SVG, kPlotWidthPx x
/// kPlotHeightPx, with grid, legend and labels, and returns without waiting (see PendingPlot).
/// Either path may be empty to skip that format, not both.
///
/// gnuplot runs as a child process (no shell) that reads its script from an unlinked temporary
/// file, so nothing blocks on a pipe while it renders; the data travel inline as datablocks, so no
/// data files are created. Series are decimated first to their PlotPointBudget (min/max per pixel
/// column, see DecimationIndices), so that a 10^6-sample log plots in a fraction of a second and
/// one-sample spikes remain visible. Labels are passed literally: "bit_speed" is not turned into a
/// subscript (gnuplot's enhanced-text mode is off), quotes are escaped. Text is UTF-8, so
/// "ω [rad/s]" works.
///
/// Throws std::invalid_argument for a malformed spec (no series, no finite point at all, unknown
/// style, length mismatch) and std::runtime_error if gnuplot is not on PATH or cannot be started,
/// all before anything is written. Failures of gnuplot itself are reported by Wait().
PendingPlot StartPlot(const PlotSpec& spec, const std::filesystem::path& png, const std::filesystem::path& svg);

/// StartPlot(spec, png, svg).Wait(): renders and returns once the image(s) are in place. Each image
/// is written to a temporary name and renamed into place, so a failed render leaves no file.
/// Jobs use OutputDirectory::Plot instead, which honours --plots and overlaps the rendering.
void RenderPlot(const PlotSpec& spec, const std::filesystem::path& png, const std::filesystem::path& svg);

/// The gnuplot script StartPlot would run (for debugging and tests). The image paths are not in it:
/// StartPlot passes them as gnuplot's arguments (`gnuplot -c script png svg`, ARG1 and ARG2), so
/// no file name needs quoting; `png` and `svg` say only which formats the script writes.
std::string GnuplotScript(const PlotSpec& spec, const std::filesystem::path& png,
                          const std::filesystem::path& svg);

/// True if an executable "gnuplot" is on PATH. The CLI can check this before a long job.
bool IsGnuplotAvailable();

/// Indices of the samples of `y` to plot when at most `max_points` (≥ 4) may be drawn. Returns all
/// indices if y.size() ≤ max_points. Otherwise the samples are cut into (max_points - 2) / 2
/// buckets of consecutive indices, and each bucket contributes its minimum and its maximum, in
/// index order, so the envelope of the signal, including single-sample spikes, is what gets drawn.
/// With max_points = MaxLinePoints(width) a bucket is at most one pixel column wide. The first and
/// last samples are always kept. A bucket with no finite value contributes one non-finite sample,
/// so a gap at least two buckets wide stays visible (a narrower one is below a pixel column). Buckets
/// are by index, which assumes roughly uniform sampling (a logged time series). The result is
/// strictly increasing.
std::vector<std::size_t> DecimationIndices(const std::vector<double>& y, std::size_t max_points);

/// `text` as a double-quoted gnuplot string literal: \\ and " escaped, line breaks replaced by spaces.
std::string GnuplotQuote(const std::string& text);

}  // namespace derrick::app
