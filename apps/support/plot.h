#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace derrick::app {

/// Which y axis a series is drawn against.
enum class PlotAxis { kY1, kY2 };

/// One curve of a plot. `x` and `y` have the same length (std::invalid_argument otherwise).
/// Non-finite values are gaps: the line is broken there.
struct PlotSeries {
  std::string label;             ///< Legend entry; empty = not in the legend.
  std::vector<double> x, y;
  /// A gnuplot plotting style, one of: "lines", "steps" (zero-order hold: a sampled command),
  /// "points", "linespoints", "impulses", "dots". Anything else is std::invalid_argument, because
  /// the style is pasted into the gnuplot script.
  std::string style = "lines";
  PlotAxis axis = PlotAxis::kY1;
  bool dashed = false;           ///< E.g. for the reference a response is plotted against.
};

/// A whole figure: one panel, up to two y axes.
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
};

/// Longest series passed to gnuplot; longer ones are decimated (see DecimationIndices).
inline constexpr std::size_t kMaxPlotPoints = 20000;

/// Renders `spec` with gnuplot into a PNG (pngcairo, 1200x700 px) and an SVG (1200x700) of the same
/// figure, with grid, legend and labels. Either path may be empty to skip that format.
///
/// gnuplot runs as a child process (no shell) fed through a pipe; the data travel inline as
/// datablocks, so no data files are created. Series longer than kMaxPlotPoints are decimated by
/// min/max buckets first, so that a 10^6-sample log plots in well under a second and one-sample
/// spikes remain visible. Labels are passed literally: "bit_speed" is not turned into a subscript
/// (gnuplot's enhanced-text mode is off), quotes are escaped. Text is UTF-8, so "ω [rad/s]" works.
///
/// Each image is written to a temporary name and renamed into place, so a failed render leaves no
/// file. Throws std::invalid_argument for a malformed spec (no series, no finite point at all,
/// unknown style, length mismatch), std::runtime_error if gnuplot is not on PATH, exits with a
/// non-zero status (the message holds the status and gnuplot's stderr) or produces an empty file.
void RenderPlot(const PlotSpec& spec, const std::filesystem::path& png, const std::filesystem::path& svg);

/// The gnuplot script RenderPlot would run (for debugging and tests).
std::string GnuplotScript(const PlotSpec& spec, const std::filesystem::path& png,
                          const std::filesystem::path& svg);

/// True if an executable "gnuplot" is on PATH. The CLI can check this before a long job.
bool IsGnuplotAvailable();

/// Indices of the samples of `y` to plot when at most `max_points` (≥ 4) may be drawn. Returns all
/// indices if y.size() ≤ max_points. Otherwise the samples are cut into (max_points - 2) / 2
/// buckets of consecutive indices, and each bucket contributes its minimum and its maximum, in
/// index order, so the envelope of the signal, including single-sample spikes, is what gets drawn.
/// The first and last samples are always kept. A bucket with no finite value contributes one
/// non-finite sample, so the gap stays visible. Buckets are by index, which assumes roughly
/// uniform sampling (a logged time series). The result is strictly increasing.
std::vector<std::size_t> DecimationIndices(const std::vector<double>& y, std::size_t max_points);

/// `text` as a single-quoted gnuplot string literal: ' doubled, line breaks replaced by spaces.
std::string GnuplotQuote(const std::string& text);

}  // namespace derrick::app
