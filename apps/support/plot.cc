#include "support/plot.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>

#include "support/number_format.h"
#include "support/child_process.h"
#include "support/interrupt_cleanup.h"
#include "support/output_directory.h"

extern char** environ;

namespace derrick::app {
namespace fs = std::filesystem;
namespace {

constexpr std::array<std::string_view, 7> kStyles = {"lines", "steps", "points", "linespoints", "impulses", "dots",
                                                     "filledcurves"};

// A colour-blind-friendly cycle (Matplotlib's "tab10") instead of gnuplot's default, whose fifth
// colour is a yellow that is unreadable on white.
constexpr std::array<std::string_view, 8> kColours = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                      "#9467bd", "#8c564b", "#e377c2", "#17becf"};

// The extra colours of PlotColour, after the cycle's eight: olive (tab10's), grey, black.
constexpr std::array<std::string_view, 3> kExtraColours = {"#bcbd22", "#7f7f7f", "#000000"};

// gnuplot point types of PlotMarker, in its order (7 filled circle, 6 open circle, 4 open square,
// 8 open triangle, 12 open diamond, 13 filled diamond, 2 cross, 1 plus).
constexpr std::array<int, 8> kPointTypes = {7, 6, 4, 8, 12, 13, 2, 1};

bool Plottable(double x, double y, const PlotSpec& spec) {
  return std::isfinite(x) && std::isfinite(y) && (!spec.log_x || x > 0) && (!spec.log_y || y > 0);
}

}  // namespace

void ValidatePlotSpec(const PlotSpec& spec) {
  if (spec.series.empty()) throw std::invalid_argument("plot '" + spec.title + "': no series");
  bool any_point = false;
  for (const PlotSeries& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': " +
                                  std::to_string(s.x.size()) + " x values but " + std::to_string(s.y.size()) +
                                  " y values");
    }
    if (std::find(kStyles.begin(), kStyles.end(), s.style) == kStyles.end()) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': unknown style '" +
                                  s.style + "'");
    }
    if (!(s.marker_size > 0.0) || !std::isfinite(s.marker_size)) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': marker size must be positive");
    }
    for (std::size_t i = 0; i < s.x.size() && !any_point; ++i) any_point = Plottable(s.x[i], s.y[i], spec);
  }
  if (!spec.x_tick_labels.empty() && spec.x_tick_labels.size() != spec.x_ticks.size()) {
    throw std::invalid_argument("plot '" + spec.title + "': " + std::to_string(spec.x_tick_labels.size()) +
                                " x tick labels for " + std::to_string(spec.x_ticks.size()) + " x ticks");
  }
  if (spec.x_range && !(std::isfinite(spec.x_range->first) && std::isfinite(spec.x_range->second) &&
                        spec.x_range->first < spec.x_range->second && (!spec.log_x || spec.x_range->first > 0.0))) {
    throw std::invalid_argument("plot '" + spec.title + "': x_range must be finite with min < max (and min > 0 on a log axis)");
  }
  if (spec.y_range && !(std::isfinite(spec.y_range->first) && std::isfinite(spec.y_range->second) &&
                        spec.y_range->first < spec.y_range->second && (!spec.log_y || spec.y_range->first > 0.0))) {
    throw std::invalid_argument("plot '" + spec.title + "': y_range must be finite with min < max (and min > 0 on a log axis)");
  }
  if (!spec.panel_labels.empty()) {
    if (spec.log_y) throw std::invalid_argument("plot '" + spec.title + "': small multiples take a linear y axis");
    for (const PlotSeries& s : spec.series) {
      if (s.axis != PlotAxis::kY1 || s.panel >= spec.panel_labels.size()) {
        throw std::invalid_argument("plot '" + spec.title + "', series '" + s.label + "': in small multiples a series is on the left axis of one of the " +
                                    std::to_string(spec.panel_labels.size()) + " panels");
      }
    }
  }
  // gnuplot would fail with "x range is invalid"; say what is actually wrong instead.
  if (!any_point) {
    throw std::invalid_argument("plot '" + spec.title + "': no series has a finite" +
                                std::string(spec.log_x || spec.log_y ? ", positive (log axis)" : "") + " point");
  }
}

namespace {

void AppendPlotNumber(std::string& out, double value) {
  if (std::isfinite(value)) {
    AppendNumber(out, value, 10);
  } else {
    out += "NaN";  // gnuplot treats it as undefined and breaks the line there.
  }
}

// The line type of series `index`: its palette entry (by index, or pinned), or an extra colour on
// linetype 1's width and dash.
std::string LineType(const PlotSeries& s, std::size_t index) {
  if (s.colour == PlotColour::kAuto) return "lt " + std::to_string(index % kColours.size() + 1);
  const auto pinned = static_cast<std::size_t>(s.colour) - 1;  // kBlue is linetype 1
  if (pinned < kColours.size()) return "lt " + std::to_string(pinned + 1);
  return "lt 1 lc rgb '" + std::string(kExtraColours[pinned - kColours.size()]) + "'";
}

// The plot command of one panel: the series `in_panel` selects. Each series keeps its linetype by
// its index in the whole figure, so its colour is the same in every panel.
bool InMainPanel(const PlotSeries& s) { return s.axis != PlotAxis::kLower; }
bool InLowerPanel(const PlotSeries& s) { return s.axis == PlotAxis::kLower; }

std::string PlotCommand(const PlotSpec& spec, const std::function<bool(const PlotSeries&)>& in_panel) {
  std::string command = "plot ";
  bool first = true;
  // Dashed series (references, bounds, limits) are drawn last, on top: a response that follows its
  // reference would otherwise cover it.
  std::vector<std::size_t> order;
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; i < spec.series.size(); ++i) {
      if (spec.series[i].dashed == (pass == 1)) order.push_back(i);
    }
  }
  for (std::size_t i : order) {
    const PlotSeries& s = spec.series[i];
    if (!in_panel(s)) continue;
    const std::string style = (spec.steps && s.style == "lines") ? "steps" : s.style;
    if (!first) command += ", \\\n     ";
    first = false;
    // A region: filled down to the bottom of the frame, translucent, so that what lies in it shows.
    const std::string drawn = style == "filledcurves" ? "filledcurves x1 fs transparent solid 0.15 noborder" : style;
    command += "$D" + std::to_string(i) + " using 1:2 with " + drawn + " " + LineType(s, i);
    if (s.dashed) command += " dt 2";
    if (style == "points" || style == "linespoints") {
      command += " pt " + std::to_string(kPointTypes[static_cast<std::size_t>(s.marker)]) + " ps ";
      AppendNumber(command, s.marker_size, 4);
    }
    command += s.axis == PlotAxis::kY2 ? " axes x1y2" : " axes x1y1";  // the lower panel's own y1
    command += s.label.empty() ? " notitle" : " title " + GnuplotQuote(s.label);
  }
  return command + "\n";
}

// A file descriptor closed on scope exit.
class UniqueFd final {
 public:
  explicit UniqueFd(int fd = -1) : fd_(fd) {}
  ~UniqueFd() {
    if (fd_ >= 0) ::close(fd_);
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// An unlinked temporary file, open for reading and writing, not inherited by other children
// (O_CLOEXEC: several gnuplots run at once, and each must see only its own files).
UniqueFd AnonymousTempFile() {
  std::error_code ec;
  fs::path dir = fs::temp_directory_path(ec);
  if (ec) dir = "/tmp";
  std::string name = (dir / "derrick-gnuplot-XXXXXX").string();
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error("gnuplot: cannot create a temporary file in '" + dir.string() + "': " + std::strerror(errno));
  }
  ::unlink(name.c_str());
  return UniqueFd(fd);
}

void WriteAll(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("gnuplot: cannot write its script: ") + std::strerror(errno));
    }
    data.remove_prefix(static_cast<std::size_t>(n));
  }
}

std::string ReadAllFrom(int fd) {
  std::string text;
  char buffer[4096];
  off_t offset = 0;
  while (true) {
    const ssize_t n = ::pread(fd, buffer, sizeof(buffer), offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    offset += n;
  }
  return text;
}

// Blocks until `pid` exits; returns its wait status.
int WaitFor(pid_t pid) {
  const int wait_status = WaitForChild(pid);
  if (wait_status < 0) throw std::runtime_error(std::string("gnuplot: waitpid failed: ") + std::strerror(errno));
  return wait_status;
}

bool NonEmptyFile(const fs::path& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  return !ec && size > 0;
}

}  // namespace

std::string GnuplotQuote(const std::string& text) {
  // Double-quoted: gnuplot reads \\ and \" there reliably, and nothing else of ours is special (no
  // macro expansion inside quotes). Single quotes doubled ('') are not: gnuplot 5.4 misparses two
  // of them in a row, so a name such as q''x broke the script (issue 13, item 9).
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '\\' || c == '"') {
      quoted += '\\';
      quoted += c;
    } else if (c == '\n' || c == '\r') {
      quoted += ' ';  // A line break would end the gnuplot command.
    } else {
      quoted += c;
    }
  }
  return quoted + "\"";
}

std::vector<std::size_t> DecimationIndices(const std::vector<double>& y, std::size_t max_points) {
  const std::size_t n = y.size();
  std::vector<std::size_t> kept;
  if (n <= max_points) {
    kept.resize(n);
    for (std::size_t i = 0; i < n; ++i) kept[i] = i;
    return kept;
  }
  if (max_points < 4) throw std::invalid_argument("DecimationIndices: max_points must be at least 4");
  const std::size_t buckets = (max_points - 2) / 2;
  kept.reserve(2 * buckets + 2);
  kept.push_back(0);
  // Buckets cover the interior samples 1 .. n-2; bucket b holds [begin_b, begin_{b+1}).
  const std::size_t interior = n - 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = 1 + b * interior / buckets;
    const std::size_t end = 1 + (b + 1) * interior / buckets;
    std::size_t lo = end, hi = end;
    for (std::size_t i = begin; i < end; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (lo == end || y[i] < y[lo]) lo = i;
      if (hi == end || y[i] > y[hi]) hi = i;
    }
    if (lo == end) {
      if (begin < end) kept.push_back(begin);  // All non-finite: keep one, as a gap.
      continue;
    }
    kept.push_back(std::min(lo, hi));
    if (hi != lo) kept.push_back(std::max(lo, hi));
  }
  kept.push_back(n - 1);
  return kept;
}

namespace {

// The tick format of one y axis: as many significant digits as the tick step needs against the
// values' size, at least 3 and at least the integer part's (up to 6). Gnuplot's "% h" without a precision prints tick labels to a precision
// of its own choosing, and on a span of a fifth of the values' size that is 2 digits: ticks 1.25e-4
// and 1.3e-4 both printed 0.00013. A precision given (% .3h) is honoured, and %g drops the zeros a
// round tick does not need. When the span is tiny against the size (0.648744 on every tick), a fixed
// number of decimals (%.Nf), as many as the span needs. Linear axes only.
std::string YFormat(const PlotSpec& spec, PlotAxis axis, const std::string& name) {
  // Decades as %g writes them (100, 1, 0.001, 1e-05): gnuplot's own "% h" printed them with a
  // common count of decimals, "100.0000000" down to "0.0000001".
  if (spec.log_y && axis != PlotAxis::kLower) return "set format " + name + " '%g'\n";
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : spec.series) {
    if (s.axis != axis) continue;
    for (double v : s.y) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (!(hi > lo)) return "set format " + name + " '% h'\n";
  const double size = std::max(std::abs(lo), std::abs(hi));
  // About 5 ticks over the span: a tick step of span/5 must show in the last digit printed.
  const int digits = static_cast<int>(std::ceil(std::log10(size / ((hi - lo) / 5.0)))) + 1;
  // %g writes an exponent once the integer part has as many digits as the precision: at least as
  // many as the values' integer part has (up to %g's own 6), so 98125 prints as 98100, not 9.81e4.
  const int integer_digits = size >= 1.0 ? static_cast<int>(std::floor(std::log10(size))) + 1 : 1;
  const int precision = std::max({digits, 3, std::min(integer_digits, 6)});
  // Millions and beyond in one notation: "% .6h" wrote 2e+06 beside 800000 on one axis.
  // The same where the ticks straddle 1e-4, below which %g writes an exponent ("5e-05" beside
  // "0.00015"); the smallest tick but 0 is about a fifth of the span when the range holds 0.
  const double smallest = lo <= 0.0 && hi >= 0.0 ? (hi - lo) / 5.0 : std::min(std::abs(lo), std::abs(hi));
  const bool straddles_1e4 = size >= 1e-4 && size < 1e-3 && smallest < 1e-4;
  if ((size >= 1e6 || straddles_1e4) && digits <= 5) {
    return "set format " + name + " '%." + std::to_string(std::max(1, digits - 1)) + "e'\n";
  }
  if (digits <= 5) return "set format " + name + " '% ." + std::to_string(precision) + "h'\n";
  // A tiny span against the size: fixed decimals down to the tick step's, the same on every tick
  // (%g dropped a round tick's zeros: 0.6487446 beside 0.648744).
  const double step = (hi - lo) / 5.0;
  const int decimals = static_cast<int>(std::ceil(-std::log10(step)));
  if (size < 1e6 && decimals >= 0 && decimals <= 15) return "set format " + name + " '%." + std::to_string(decimals) + "f'\n";
  return "set format " + name + " '%." + std::to_string(std::min(digits, 15)) + "g'\n";
}

// `text` as a gnuplot string expression whose lines are its '\n'-separated parts (GnuplotQuote
// alone turns a line break into a space).
std::string QuotedLines(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  for (std::size_t end = text.find('\n'); end != std::string::npos; start = end + 1, end = text.find('\n', start)) {
    out += GnuplotQuote(text.substr(start, end - start)) + ".\"\\n\".";
  }
  return out + GnuplotQuote(text.substr(start));
}

// The longest line of a title: in 12 pt a 1200 px figure holds about 130 characters.
constexpr std::size_t kTitleLine = 110;

// The title as a gnuplot string expression, broken at spaces into lines of at most kTitleLine
// characters (a longer title, a zoom's "from t = 0.5 s: the start-up transient left out" after a
// figure's own, was cut off at both ends).
std::string TitleText(const std::string& title) {
  std::string lines;
  std::size_t start = 0;
  while (title.size() - start > kTitleLine) {
    std::size_t cut = title.rfind(' ', start + kTitleLine);
    if (cut == std::string::npos || cut <= start) cut = start + kTitleLine;  // one long word: cut it
    lines += title.substr(start, cut - start) + "\n";
    start = title[cut] == ' ' ? cut + 1 : cut;
  }
  return QuotedLines(lines + title.substr(start));
}

// Whether point k of `s` is drawn: finite, and positive on a log axis (the lower panel's y is linear).
bool Drawn(const PlotSeries& s, std::size_t k, const PlotSpec& spec) {
  if (s.axis != PlotAxis::kLower) return Plottable(s.x[k], s.y[k], spec);
  return std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && (!spec.log_x || s.x[k] > 0.0);
}

// "set xrange [first:last]\n" over every drawn point of every panel, widened by `pad` of the span
// each way, or "" when there are not two distinct x values.
std::string DataXRange(const PlotSpec& spec, double pad = 0.0) {
  double x0 = INFINITY, x1 = -INFINITY;
  for (const PlotSeries& s : spec.series) {
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (Drawn(s, k, spec)) x0 = std::min(x0, s.x[k]), x1 = std::max(x1, s.x[k]);
    }
  }
  if (!(x1 > x0)) return "";
  const double widen = pad * (x1 - x0);
  std::string range = "set xrange [";
  AppendPlotNumber(range, x0 - widen);
  range += ":";
  AppendPlotNumber(range, x1 + widen);
  return range + "]\n";
}

// The {min, max} of the drawn y values of the series `in` selects ({inf, -inf} if none).
std::pair<double, double> YDataRange(const PlotSpec& spec, const std::function<bool(const PlotSeries&)>& in) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : spec.series) {
    if (!in(s)) continue;
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      if (Drawn(s, k, spec)) lo = std::min(lo, s.y[k]), hi = std::max(hi, s.y[k]);
    }
  }
  return {lo, hi};
}

// On a log y axis spanning under three decades, ticks labelled at 2 and 5 of each decade too
// ("set ytics add (...)"): gnuplot labelled only the decades, two labels for data from 0.02 to 8.
std::string LogMinorLabels(const PlotSpec& spec) {
  auto [lo, hi] = YDataRange(spec, [](const PlotSeries& s) { return s.axis == PlotAxis::kY1; });
  if (spec.y_range) std::tie(lo, hi) = *spec.y_range;
  if (!(lo > 0.0 && hi > lo) || hi / lo >= 1e3) return "";
  std::string ticks;
  for (int d = static_cast<int>(std::floor(std::log10(lo))); d <= static_cast<int>(std::ceil(std::log10(hi))); ++d) {
    for (double m : {2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (v < lo || v > hi) continue;
      ticks += ticks.empty() ? "" : ", ";
      AppendPlotNumber(ticks, v);
    }
  }
  return ticks.empty() ? "" : "set ytics add (" + ticks + ")\n";
}

// With two y axes whose values both reach zero (a WOB of 0 off bottom beside a torque from 0),
// "set yrange ...\nset y2range ...\n" that puts both zeros at one height, each axis padded by 5 %
// of its span: autoscaled, one axis's zero sat mid-frame level with the other's -1.5, and a curve
// rising from 0 read as rising from below it. Empty when either axis's values stay off zero (a
// zero that would squash them), either would fill under a third of the frame, or the left range is
// fixed.
std::string ZeroAlignedRanges(const PlotSpec& spec) {
  if (spec.y_range || spec.log_y) return "";
  std::array<double, 2> lo{}, hi{};
  std::tie(lo[0], hi[0]) = YDataRange(spec, [](const PlotSeries& s) { return s.axis == PlotAxis::kY1; });
  std::tie(lo[1], hi[1]) = YDataRange(spec, [](const PlotSeries& s) { return s.axis == PlotAxis::kY2; });
  double zero = 0.0;  // the height of zero, as a fraction of the frame from the bottom
  for (std::size_t a = 0; a < 2; ++a) {
    if (!(lo[a] <= 0.0 && hi[a] >= 0.0)) return "";
    if (!(hi[a] > lo[a])) continue;  // a constant zero fits wherever the other axis puts zero
    const double span = hi[a] - lo[a];
    lo[a] -= 0.05 * span, hi[a] += 0.05 * span;
    zero = std::max(zero, -lo[a] / (hi[a] - lo[a]));
  }
  // A constant zero on both: nothing to align.
  if (!(hi[0] > lo[0]) && !(hi[1] > lo[1])) return "";
  for (std::size_t a = 0; a < 2; ++a) {
    if (!(hi[a] > lo[a])) lo[a] = -zero, hi[a] = 1.0 - zero;  // a unit frame around the constant
  }
  std::array<double, 2> height{};
  for (std::size_t a = 0; a < 2; ++a) {
    // The smallest frame height that holds [lo, hi] with zero at `zero`.
    height[a] = std::max(zero > 0.0 ? -lo[a] / zero : 0.0, zero < 1.0 ? hi[a] / (1.0 - zero) : 0.0);
    // An axis squashed into under a third of the frame by the other's zero (a small input sine
    // beside a negative output: it ran along the top frame): the zeros apart, each axis filled.
    if ((hi[a] - lo[a]) < height[a] / 3.0) return "";
  }
  std::string out;
  for (std::size_t a = 0; a < 2; ++a) {
    out += a == 0 ? "set yrange [" : "set y2range [";
    AppendPlotNumber(out, -zero * height[a]);
    out += ":";
    AppendPlotNumber(out, (1.0 - zero) * height[a]);
    out += "]\n";
  }
  return out;
}

// The y ticks of small multiples: "set ytics <first>, <step>, <last>" with two to four ticks on
// the 1-2-4-5 sequence, all within the values [lo, hi] (not at the padded range's edges, where a
// panel's top label ran into the label at the bottom of the panel above); gnuplot's own five or
// more ticks in a panel a sixth of the figure high printed on top of each other.
std::string PanelTicks(double lo, double hi, int most = 4) {
  const int top = static_cast<int>(std::floor(std::log10(hi - lo)));
  // The largest step that gives three ticks or more (up to `most`), else two.
  for (double fewest : {3.0, 2.0}) {
    for (int d = top; d >= top - 3; --d) {
      for (double m : {5.0, 4.0, 2.0, 1.0}) {
        const double step = m * std::pow(10.0, d);
        const double first = std::ceil(lo / step - 1e-9), last = std::floor(hi / step + 1e-9);
        if (last - first + 1.0 < fewest || last - first + 1.0 > static_cast<double>(most)) continue;
        std::string ticks = "set ytics ";
        AppendPlotNumber(ticks, first * step);
        ticks += ", ";
        AppendPlotNumber(ticks, step);
        ticks += ", ";
        AppendPlotNumber(ticks, last * step);
        return ticks + " mirror\nunset mytics\n";
      }
    }
  }
  return "set ytics mirror\nunset mytics\n";
}

// The lower panel's y ticks: two to five within its values (a third of the figure high, gnuplot's
// own put eleven labels, every 100 kN from 100 to 1200, nearly touching).
std::string LowerTicks(const PlotSpec& spec) {
  const auto [lo, hi] = YDataRange(spec, [](const PlotSeries& s) { return s.axis == PlotAxis::kLower; });
  // autofreq: a log main panel's added 2-and-5 labels (LogMinorLabels) are not this panel's.
  return hi > lo ? PanelTicks(lo, hi, 5) : "set ytics autofreq mirror\n";
}

// The y range, ticks and tick format of the panels of `spec` that `in_panel` selects (one panel,
// or all of them): the values' range padded by 8 % (y_range as given, unpadded).
std::string PanelYAxis(const PlotSpec& spec, const std::function<bool(const PlotSeries&)>& in_panel, int most_ticks) {
  auto [lo, hi] = YDataRange(spec, in_panel);
  // YFormat reads the axis's values: the panel's series alone (not a copy of the whole figure's).
  PlotSpec selected;
  for (const PlotSeries& s : spec.series) {
    if (in_panel(s)) selected.series.push_back(s);
  }
  if (spec.y_range) std::tie(lo, hi) = *spec.y_range;
  if (!(lo <= hi)) lo = -1.0, hi = 1.0;  // no finite value: a panel drawn empty
  if (!(hi > lo)) {
    // A constant (a zero error, a gain that stayed at its start) in the middle of its panel.
    const double v = lo, half = 0.5 * std::max(1.0, std::abs(v));
    lo = v - half, hi = v + half;
  }
  const double pad = spec.y_range ? 0.0 : 0.08 * (hi - lo);
  std::string range = "set yrange [";
  AppendPlotNumber(range, lo - pad);
  range += ":";
  AppendPlotNumber(range, hi + pad);
  return range + "]\n" + PanelTicks(lo, hi, most_ticks) + YFormat(selected, PlotAxis::kY1, "y");
}

// The panels of a small-multiples figure (PlotSpec::panel_labels), top to bottom between the
// title and the x label, one y range over all (so that their sizes compare) unless
// panel_own_y_range, the panel's label right of it, the x tick labels and the x label under the
// last panel only, the y label beside the middle one.
std::string SmallMultiplesCommands(const PlotSpec& spec) {
  // The x range fixed from the data, so that a panel whose series has no finite point (drawn
  // empty) does not leave gnuplot without an x range.
  // Markers at the ends (a gain schedule's first and last pipe counts) off the frames.
  const bool marked = std::any_of(spec.series.begin(), spec.series.end(), [](const PlotSeries& s) {
    return s.style == "linespoints" || s.style == "points";
  });
  const std::string range = spec.x_range ? "" : DataXRange(spec, marked ? 0.02 : 0.0);
  const std::size_t n = spec.panel_labels.size();
  // Under a title of two lines (TitleText), the panels start lower.
  const double top = spec.title.size() > kTitleLine ? 0.89 : 0.93, bottom = 0.11, gap = 0.012;
  const double height = (top - bottom) / static_cast<double>(n);
  std::string out = "set multiplot\nset lmargin at screen 0.09\nset rmargin at screen 0.87\nunset ylabel\n" + range;
  // Six panels or more are under 100 px each: three tick labels at most (four nearly touched).
  const int most_ticks = n >= 6 ? 3 : 4;
  if (!spec.panel_own_y_range) out += PanelYAxis(spec, [](const PlotSeries&) { return true; }, most_ticks);
  for (std::size_t p = 0; p < n; ++p) {
    const double panel_top = top - static_cast<double>(p) * height;
    std::string margins = "set tmargin at screen ";
    AppendNumber(margins, panel_top, 6);
    margins += "\nset bmargin at screen ";
    AppendNumber(margins, panel_top - height + gap, 6);
    out += margins + "\n";
    out += p == 0 ? "" : "unset title\n";
    out += p + 1 == n ? "set format x '% h'\nset xlabel " + GnuplotQuote(spec.x_label) + "\n" : "set format x ''\nunset xlabel\n";
    out += p == n / 2 ? "set ylabel " + GnuplotQuote(spec.y_label) + "\n" : "unset ylabel\n";
    // The panel's name beside its frame on the right, where no curve runs (inside the frame it
    // covered the first points).
    out += "set label 1 " + QuotedLines(spec.panel_labels[p]) + " at graph 1.01, graph 0.5 left front\n";
    if (spec.panel_own_y_range) out += PanelYAxis(spec, [p](const PlotSeries& s) { return s.panel == p; }, most_ticks);
    const bool labelled = std::any_of(spec.series.begin(), spec.series.end(),
                                      [&](const PlotSeries& s) { return s.panel == p && !s.label.empty(); });
    out += labelled ? "set key inside top right horizontal samplen 2 opaque\n" : "unset key\n";
    const bool drawn = std::any_of(spec.series.begin(), spec.series.end(), [&](const PlotSeries& s) { return s.panel == p; });
    out += !drawn ? "plot NaN notitle\n" : PlotCommand(spec, [p](const PlotSeries& s) { return s.panel == p; });
  }
  return out + "unset label 1\nunset multiplot\n";
}

}  // namespace

std::string GnuplotScript(const PlotSpec& spec, const fs::path& png, const fs::path& svg) {
  ValidatePlotSpec(spec);
  std::string script;
  script.reserve(64 * 1024);
  script += "set encoding utf8\n";
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    script += "$D" + std::to_string(i) + " << EOD\n";
    for (std::size_t k : DecimationIndices(s.y, PlotPointBudget(s))) {
      AppendPlotNumber(script, s.x[k]);
      script += ' ';
      AppendPlotNumber(script, s.y[k]);
      script += '\n';
    }
    script += "EOD\n";
  }
  for (std::size_t i = 0; i < kColours.size(); ++i) {
    script += "set linetype " + std::to_string(i + 1) + " lc rgb '" + std::string(kColours[i]) + "' lw 1.5 dt solid\n";
  }
  script += "set linetype cycle " + std::to_string(kColours.size()) + "\n";
  script += "set title " + TitleText(spec.title) + " font ',12'\n";
  script += "set xlabel " + GnuplotQuote(spec.x_label) + "\n";
  script += "set ylabel " + GnuplotQuote(spec.y_label) + "\n";
  const bool uses_y2 = std::any_of(spec.series.begin(), spec.series.end(),
                                   [](const PlotSeries& s) { return s.axis == PlotAxis::kY2; });
  if (uses_y2) {
    script += "set y2label " + GnuplotQuote(spec.y2_label) + "\n";
    script += "set ytics nomirror\nset y2tics\n";
    if (spec.log_y) script += "set logscale y2\n";
  }
  if (spec.log_x) script += "set logscale x\n";
  if (!spec.x_ticks.empty()) {
    std::string ticks;
    for (std::size_t i = 0; i < spec.x_ticks.size(); ++i) {
      ticks += ticks.empty() ? "" : ", ";
      if (!spec.x_tick_labels.empty()) ticks += GnuplotQuote(spec.x_tick_labels[i]) + " ";
      AppendPlotNumber(ticks, spec.x_ticks[i]);
    }
    // Long names (scenario names) slanted, each ending at its tick: upright they ran into each other.
    const bool slanted = std::any_of(spec.x_tick_labels.begin(), spec.x_tick_labels.end(),
                                     [](const std::string& l) { return l.size() > 6; });
    script += "set xtics (" + ticks + ")" + (slanted ? " rotate by 30 right" : "") + "\nunset mxtics\n";
    // The range a little beyond the outer ticks: a tick on the frame's edge went unlabelled.
    const auto [first, last] = std::minmax_element(spec.x_ticks.begin(), spec.x_ticks.end());
    std::string range = "set xrange [";
    // One tick alone on a linear axis: half a unit either side (a range of no width is refused).
    // Named ticks are categories: half a step beyond the outer ones, off the frame.
    const double pad = spec.log_x                     ? 0.0
                       : !spec.x_tick_labels.empty() ? 0.5
                       : *last > *first              ? 0.03 * (*last - *first)
                                                     : 0.5 * std::max(1.0, std::abs(*first));
    AppendPlotNumber(range, spec.log_x ? *first / 1.08 : *first - pad);
    range += ":";
    AppendPlotNumber(range, spec.log_x ? *last * 1.08 : *last + pad);
    script += range + "]\n";
  } else if (spec.x_integer) {
    double lo = INFINITY, hi = -INFINITY;
    for (const PlotSeries& s : spec.series) {
      for (double x : s.x) {
        if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
      }
    }
    const double step = hi > lo ? std::max(1.0, std::ceil((hi - lo) / 10.0)) : 1.0;
    script += "set xtics " + std::to_string(static_cast<long long>(step)) + "\nset format x '%.0f'\n";
  }
  if (spec.log_y) script += "set logscale y\n" + LogMinorLabels(spec);
  script += std::string(spec.x_ticks.empty() && !spec.x_integer ? "set mxtics\n" : "") + "set mytics\n";
  script += "set grid xtics ytics mxtics mytics lt 1 lc rgb '#c8c8c8' lw 1, lt 1 lc rgb '#ececec' lw 1\n";
  // Time series start and end at the data; y keeps gnuplot's margin to the next tic.
  if (spec.x_range) {
    std::string range = "set xrange [";
    AppendPlotNumber(range, spec.x_range->first);
    range += ":";
    AppendPlotNumber(range, spec.x_range->second);
    script += range + "]\n";
  } else if (spec.x_ticks.empty()) {
    script += "set autoscale xfix\n";
    // With a lower panel, one x range over both: autoscaled each on its own series, a lower series
    // that starts later (a deviation from a 90 % crossing on) was drawn shifted against the panel above.
    if (std::any_of(spec.series.begin(), spec.series.end(), [](const PlotSeries& s) { return s.axis == PlotAxis::kLower; })) {
      script += DataXRange(spec);
    }
  }
  // y padded by 5 % of the span each way: a curve or a limit at the data's extreme stays off the frame.
  // A scatter (every series points), x too: its extreme points sat half outside the frame.
  const bool scatter = std::all_of(spec.series.begin(), spec.series.end(), [](const PlotSeries& s) {
    return s.style == "points" || s.style == "dots" || s.x.size() <= 2;
  }) && std::any_of(spec.series.begin(), spec.series.end(), [](const PlotSeries& s) { return s.style == "points" || s.style == "dots"; });
  // Markers at the ends of a line (a cost per iteration, a sweep's points) were cut in half by the
  // frame: a line with markers is padded in x as a scatter is.
  const bool marked_ends = std::any_of(spec.series.begin(), spec.series.end(), [](const PlotSeries& s) {
    return s.style == "linespoints" || (s.style == "points" && s.x.size() > 2);
  });
  script += scatter || marked_ends ? "set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05\n"
                                   : "set offsets 0, 0, graph 0.05, graph 0.05\n";
  script += "set key outside below center horizontal Left reverse samplen 3 width 2 height 1.5\n";
  script += "set border lw 1\n";

  const bool uses_lower = std::any_of(spec.series.begin(), spec.series.end(),
                                      [](const PlotSeries& s) { return s.axis == PlotAxis::kLower; });
  std::string y_range;
  if (spec.y_range) {
    y_range = "set yrange [";
    AppendPlotNumber(y_range, spec.y_range->first);
    y_range += ":";
    AppendPlotNumber(y_range, spec.y_range->second);
    y_range += "]\n";
  } else if (uses_y2) {
    y_range = ZeroAlignedRanges(spec);
  }
  // The right axis padded as the left one (gnuplot's offsets pad only y1: an input sine's peaks
  // lay on the top and bottom frames).
  if (uses_y2 && !spec.log_y && y_range.find("y2range") == std::string::npos) {
    const auto [lo, hi] = YDataRange(spec, [](const PlotSeries& s) { return s.axis == PlotAxis::kY2; });
    if (hi > lo) {
      y_range += "set y2range [";
      AppendPlotNumber(y_range, lo - 0.05 * (hi - lo));
      y_range += ":";
      AppendPlotNumber(y_range, hi + 0.05 * (hi - lo));
      y_range += "]\n";
    }
  }
  std::string plot;
  if (!uses_lower) {
    plot = y_range + YFormat(spec, PlotAxis::kY1, "y") + (uses_y2 ? YFormat(spec, PlotAxis::kY2, "y2") : "") +
           PlotCommand(spec, InMainPanel);
  } else {
    // Two panels with the same left and right margins, so that their x axes line up; the x label
    // and the x tick labels only under the lower one.
    plot = "set multiplot\nset lmargin at screen 0.09\nset rmargin at screen " + std::string(uses_y2 ? "0.91" : "0.97") +
           "\nset origin 0,0.34\nset size 1,0.66\nunset xlabel\nset format x ''\nset bmargin 1\n"
           "set key outside top center horizontal\n" + y_range +
           YFormat(spec, PlotAxis::kY1, "y") + (uses_y2 ? YFormat(spec, PlotAxis::kY2, "y2") : "") + PlotCommand(spec, InMainPanel) +
           "set origin 0,0\nset size 1,0.34\nunset title\nset tmargin 0.5\nset bmargin 5\nset format x '% h'\nset xlabel " +
           GnuplotQuote(spec.x_label) + "\nset ylabel " + GnuplotQuote(spec.lower_label) +
           "\nunset y2label\nunset y2tics\nunset logscale y\nset autoscale y\n" + LowerTicks(spec) + YFormat(spec, PlotAxis::kLower, "y") +
           // The lower panel's key under its x label: inside, even opaque, it hid the curves where
           // they settle (top right), which is what an error panel is read for.
           "set key outside below center horizontal samplen 2 height 0.5\n" + PlotCommand(spec, InLowerPanel) +
           "unset multiplot\n";
  }
  if (!spec.panel_labels.empty()) plot = SmallMultiplesCommands(spec);
  const std::string size = std::to_string(kPlotWidthPx) + "," + std::to_string(kPlotHeightPx);
  if (!png.empty()) {
    script += "set terminal pngcairo size " + size + " font 'Sans,10' noenhanced background '#ffffff'\n";
    // The file names are gnuplot's arguments (-c), never text in the script: any name is safe.
    script += "set output ARG1\n" + plot;
  }
  if (!svg.empty()) {
    script += "set terminal svg size " + size + " fixed font 'Sans,10' noenhanced background '#ffffff'\n";
    script += "set output ARG2\n" + plot;
  }
  script += "unset output\n";  // Closes (flushes) the last file before gnuplot exits.
  return script;
}

PendingPlot StartPlot(const PlotSpec& spec, const fs::path& png, const fs::path& svg) {
  if (png.empty() && svg.empty()) throw std::invalid_argument("StartPlot: no output path");
  PendingPlot plot;
  plot.title_ = spec.title;
  plot.png_ = png;
  plot.svg_ = svg;
  plot.png_temp_ = png.empty() ? fs::path() : UniqueSiblingPath(png, "tmp");
  plot.svg_temp_ = svg.empty() ? fs::path() : UniqueSiblingPath(svg, "tmp");
  const std::string script = GnuplotScript(spec, plot.png_temp_, plot.svg_temp_);

  // The script goes into a file rather than a pipe: the child reads it at its own pace, and
  // StartPlot returns as soon as the child exists.
  UniqueFd script_fd = AnonymousTempFile();
  WriteAll(script_fd.get(), script);
  if (::lseek(script_fd.get(), 0, SEEK_SET) != 0) {
    throw std::runtime_error(std::string("gnuplot: cannot rewind its script: ") + std::strerror(errno));
  }
  UniqueFd stderr_fd = AnonymousTempFile();

  // `gnuplot -d`: ignore the user's ~/.gnuplot, so output does not depend on who runs it.
  // `/dev/stdin` as the script file rather than plain stdin: gnuplot reads an interactive stdin one
  // byte per read() call (120 000 system calls for a figure of three 2400-point lines, 0.26 s),
  // a script file through stdio (0.07 s); the file is the same, opened again.
  // posix_spawnp rather than popen: no shell to quote for, and stderr can be captured.
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, script_fd.get(), STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, stderr_fd.get(), STDERR_FILENO);
  char arg0[] = "gnuplot";
  char arg1[] = "-d";
  char arg2[] = "-c";
  char arg3[] = "/dev/stdin";
  std::string png_arg = plot.png_temp_.string(), svg_arg = plot.svg_temp_.string();
  char* argv[] = {arg0, arg1, arg2, arg3, png_arg.data(), svg_arg.data(), nullptr};
  pid_t pid = 0;
  const int spawn_error = SpawnChildForCleanup(argv, &actions, SIGKILL, &pid);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) {
    if (spawn_error == ENOENT) {
      throw std::runtime_error("gnuplot: not found on PATH (install the gnuplot-nox package, or use --plots none)");
    }
    throw std::runtime_error(std::string("gnuplot: cannot start: ") + std::strerror(spawn_error));
  }
  plot.pid_ = pid;
  plot.stderr_fd_ = stderr_fd.release();
  return plot;
}

PendingPlot::~PendingPlot() { Abandon(); }

PendingPlot::PendingPlot(PendingPlot&& other) noexcept
    : pid_(std::exchange(other.pid_, -1)),
      stderr_fd_(std::exchange(other.stderr_fd_, -1)),
      title_(std::move(other.title_)),
      png_(std::move(other.png_)),
      svg_(std::move(other.svg_)),
      png_temp_(std::move(other.png_temp_)),
      svg_temp_(std::move(other.svg_temp_)) {}

PendingPlot& PendingPlot::operator=(PendingPlot&& other) noexcept {
  if (this != &other) {
    Abandon();
    pid_ = std::exchange(other.pid_, -1);
    stderr_fd_ = std::exchange(other.stderr_fd_, -1);
    title_ = std::move(other.title_);
    png_ = std::move(other.png_);
    svg_ = std::move(other.svg_);
    png_temp_ = std::move(other.png_temp_);
    svg_temp_ = std::move(other.svg_temp_);
  }
  return *this;
}

void PendingPlot::Abandon() noexcept {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int ignored_status = 0;
    while (::waitpid(pid_, &ignored_status, 0) < 0 && errno == EINTR) {
    }
    UnregisterChildForCleanup(pid_);
    pid_ = -1;
  }
  if (stderr_fd_ >= 0) ::close(std::exchange(stderr_fd_, -1));
  std::error_code ignored;
  if (!png_temp_.empty()) fs::remove(png_temp_, ignored);
  if (!svg_temp_.empty()) fs::remove(svg_temp_, ignored);
  png_temp_.clear();
  svg_temp_.clear();
}

void PendingPlot::Wait() {
  if (pid_ <= 0) return;
  try {
    const int wait_status = WaitFor(pid_);
    UnregisterChildForCleanup(pid_);
    pid_ = -1;
    const UniqueFd stderr_fd(std::exchange(stderr_fd_, -1));
    std::string problem;
    if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) != 0) {
      problem = "exit status " + std::to_string(WEXITSTATUS(wait_status));
    } else if (WIFSIGNALED(wait_status)) {
      problem = "killed by signal " + std::to_string(WTERMSIG(wait_status));
    } else if ((!png_temp_.empty() && !NonEmptyFile(png_temp_)) || (!svg_temp_.empty() && !NonEmptyFile(svg_temp_))) {
      problem = "exit status 0 but an output file is missing or empty";
    }
    if (!problem.empty()) {
      std::string text = ReadAllFrom(stderr_fd.get());
      constexpr std::size_t kMaxText = 4000;  // The tail holds the error; the head may be data echo.
      if (text.size() > kMaxText) text = "..." + text.substr(text.size() - kMaxText);
      throw std::runtime_error("gnuplot failed to render '" + title_ + "' (" + problem + ")" +
                               (text.empty() ? std::string() : ":\n" + text));
    }
    if (!png_.empty()) fs::rename(png_temp_, png_);
    png_temp_.clear();
    if (!svg_.empty()) fs::rename(svg_temp_, svg_);
    svg_temp_.clear();
  } catch (...) {
    // All or nothing: an image already renamed goes too.
    std::error_code ignored;
    if (png_temp_.empty() && !png_.empty()) fs::remove(png_, ignored);
    Abandon();
    throw;
  }
}

void RenderPlot(const PlotSpec& spec, const fs::path& png, const fs::path& svg) { StartPlot(spec, png, svg).Wait(); }

PlotSpec CategoryFigure(std::string title, std::string x_label, std::string y_label, const std::vector<std::string>& names,
                        const std::vector<CategorySeries>& series) {
  PlotSpec spec;
  spec.title = std::move(title);
  spec.x_label = std::move(x_label);
  spec.y_label = std::move(y_label);
  for (std::size_t i = 0; i < names.size(); ++i) spec.x_ticks.push_back(static_cast<double>(i + 1));
  spec.x_tick_labels = names;
  bool positive = true;
  double lo = INFINITY, hi = -INFINITY;
  for (const CategorySeries& c : series) {
    if (c.values.size() != names.size()) {
      throw std::invalid_argument("plot '" + spec.title + "', series '" + c.label + "': " + std::to_string(c.values.size()) +
                                  " values for " + std::to_string(names.size()) + " names");
    }
    PlotSeries s{c.label, spec.x_ticks, c.values, "points"};
    s.colour = c.colour;
    s.marker = c.marker;
    s.marker_size = 1.5;
    spec.series.push_back(std::move(s));
    for (double v : c.values) {
      if (!std::isfinite(v)) continue;  // a name without this value: no marker
      positive = positive && v > 0.0;
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  // Logarithmic where the values span a decade or more, a quarter of a decade beyond them; within a
  // decade the log axis showed a flat row of markers on three empty decades, so linear there.
  spec.log_y = positive && hi >= 10.0 * lo;
  if (spec.log_y) spec.y_range = std::pair{lo / std::pow(10.0, 0.25), hi * std::pow(10.0, 0.25)};
  // Linear, values >= 0 (an ISE, a cost) from zero: autoscaled, three ISEs 0.8 % apart filled the
  // whole height and read as a ranking.
  if (!spec.log_y && lo >= 0.0 && hi > 0.0) spec.y_range = std::pair{0.0, 1.08 * hi};
  return spec;
}

std::size_t PlotPointBudget(const PlotSeries& s, int width_px) {
  if (s.style == "points" || s.style == "dots") return kMaxScatterPoints;
  return MaxLinePoints(width_px);
}

std::string ToString(PlotFormats formats) {
  switch (formats) {
    case PlotFormats::kPng: return "png";
    case PlotFormats::kSvg: return "svg";
    case PlotFormats::kAll: return "all";
    case PlotFormats::kNone: return "none";
  }
  return "?";
}

std::optional<PlotFormats> ParsePlotFormats(std::string_view text) {
  for (PlotFormats f : {PlotFormats::kPng, PlotFormats::kSvg, PlotFormats::kAll, PlotFormats::kNone}) {
    if (text == ToString(f)) return f;
  }
  return std::nullopt;
}

bool IsGnuplotAvailable() {
  const char* path_env = std::getenv("PATH");
  std::string_view path = path_env != nullptr ? path_env : "/usr/bin:/bin";
  while (true) {
    const std::size_t colon = path.find(':');
    const std::string_view dir = path.substr(0, colon);
    const fs::path candidate = (dir.empty() ? fs::path(".") : fs::path(dir)) / "gnuplot";
    struct stat info{};
    if (::stat(candidate.c_str(), &info) == 0 && S_ISREG(info.st_mode) && ::access(candidate.c_str(), X_OK) == 0) {
      return true;
    }
    if (colon == std::string_view::npos) return false;
    path.remove_prefix(colon + 1);
  }
}

}  // namespace derrick::app
