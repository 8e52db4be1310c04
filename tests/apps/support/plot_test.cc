#include "support/plot.h"

#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "support/number_format.h"
#include "temp_dir.h"
#include "skip.h"

namespace derrick::app {
namespace {

namespace fs = std::filesystem;

PlotSpec ResponseSpec() {
  PlotSpec spec;
  spec.title = "Bit speed: the driller's setpoint";  // A quote, to exercise escaping.
  spec.x_label = "time [s]";
  spec.y_label = "bit_speed [rad/s]";  // An underscore, which enhanced text would turn into a subscript.
  spec.y2_label = "motor torque [kN m]";
  PlotSeries response{"bit_speed", {}, {}};
  PlotSeries reference{"reference", {}, {}};
  reference.dashed = true;
  PlotSeries torque{"motor_torque", {}, {}, "steps", PlotAxis::kY2};
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.025 * i;
    response.x.push_back(t);
    response.y.push_back(10.0 * (1.0 - std::exp(-t) * std::cos(3.0 * t)));
    reference.x.push_back(t);
    reference.y.push_back(10.0);
    if (i % 20 == 0) {
      torque.x.push_back(t);
      torque.y.push_back(5.0 * std::exp(-0.3 * t));
    }
  }
  spec.series = {response, reference, torque};
  return spec;
}

using testing::ScopedPath;

TEST_CASE("RenderPlot writes a PNG and an SVG with the labels", "[app]") {
  if (!IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  testing::TempDir tmp;
  const fs::path png = tmp.path() / "bit_speed.png";
  const fs::path svg = tmp.path() / "bit_speed.svg";
  RenderPlot(ResponseSpec(), png, svg);

  const std::string png_bytes = testing::ReadFile(png);
  REQUIRE(png_bytes.size() > 8);
  CHECK(png_bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));  // The PNG signature.
  CHECK(png_bytes.size() > 10000);  // A blank 1200x700 image compresses to far less than a drawn plot.

  const std::string svg_text = testing::ReadFile(svg);
  CHECK(svg_text.find("<svg") != std::string::npos);
  // Labels arrive literally: the underscore survives, the title's quote is not lost.
  CHECK(svg_text.find("bit_speed [rad/s]") != std::string::npos);
  CHECK(svg_text.find("motor torque [kN m]") != std::string::npos);
  CHECK(svg_text.find("driller") != std::string::npos);
  CHECK(svg_text.find("reference") != std::string::npos);
  // Only the two images remain: the temporary names were renamed away.
  CHECK(testing::Entries(tmp.path()) == std::vector<std::string>{"bit_speed.png", "bit_speed.svg"});
}

TEST_CASE("RenderPlot plots a very long series with a spike, and log axes", "[app]") {
  if (!IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  testing::TempDir tmp;
  PlotSpec spec;
  spec.title = "cost against iteration";
  spec.x_label = "iteration";
  spec.y_label = "cost";
  spec.log_y = true;
  PlotSeries cost{"cost", {}, {}};
  const std::size_t n = 1000000;
  cost.x.resize(n);
  cost.y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cost.x[i] = static_cast<double>(i);
    cost.y[i] = 1.0 + 1.0 / (1.0 + static_cast<double>(i));
  }
  cost.y[n / 2] = 1e3;
  cost.y[n / 3] = std::numeric_limits<double>::quiet_NaN();
  spec.series = {cost};
  RenderPlot(spec, tmp.path() / "cost.png", "");  // PNG only.
  CHECK(testing::ReadFile(tmp.path() / "cost.png").substr(1, 3) == "PNG");
  CHECK(testing::Entries(tmp.path()) == std::vector<std::string>{"cost.png"});
}

TEST_CASE("RenderPlot reports gnuplot's failure with its status and message, and leaves no file", "[app]") {
  if (!IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  testing::TempDir tmp;
  // gnuplot cannot open an output file in a directory that does not exist.
  const fs::path missing = tmp.path() / "no_such_dir";
  try {
    RenderPlot(ResponseSpec(), missing / "a.png", missing / "a.svg");
    FAIL("RenderPlot did not throw");
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    CHECK(message.find("exit status") != std::string::npos);
    CHECK(message.find("cannot open") != std::string::npos);  // gnuplot's own stderr text.
  }
  CHECK(testing::Entries(tmp.path()).empty());
}

TEST_CASE("RenderPlot without gnuplot on PATH throws std::runtime_error", "[app]") {
  testing::TempDir tmp;
  ScopedPath empty_path(tmp.path().string());  // A directory without gnuplot.
  CHECK_FALSE(IsGnuplotAvailable());
  CHECK_THROWS_WITH(RenderPlot(ResponseSpec(), tmp.path() / "a.png", tmp.path() / "a.svg"),
                    Catch::Contains("not found"));
  CHECK(testing::Entries(tmp.path()).empty());
}

TEST_CASE("RenderPlot rejects malformed specifications before running gnuplot", "[app]") {
  testing::TempDir tmp;
  const fs::path png = tmp.path() / "a.png";
  PlotSpec spec = ResponseSpec();
  SECTION("length mismatch") { spec.series[0].y.pop_back(); }
  SECTION("style outside the list") { spec.series[0].style = "lines; system 'rm -rf ~'"; }
  SECTION("no series") { spec.series.clear(); }
  SECTION("no finite point") {
    spec.series = {PlotSeries{"nan", {0.0, 1.0}, {std::nan(""), std::nan("")}}};
  }
  SECTION("no positive point on a log axis") {
    spec.log_y = true;
    spec.series = {PlotSeries{"zero", {0.0, 1.0}, {0.0, -1.0}}};
  }
  SECTION("a marker size that is not positive") { spec.series[0].marker_size = 0.0; }
  SECTION("a y range that is empty or not finite") {
    spec.y_range = std::pair{2.0, GENERATE(2.0, 1.0, std::numeric_limits<double>::infinity())};
  }
  CHECK_THROWS_AS(RenderPlot(spec, png, ""), std::invalid_argument);
  CHECK(testing::Entries(tmp.path()).empty());
}

TEST_CASE("GnuplotScript: escaping, second axis, log scale and step style", "[app]") {
  CHECK(GnuplotQuote("driller's \"setpoint\"\nline \\ q''x") == "\"driller's \\\"setpoint\\\" line \\\\ q''x\"");
  PlotSpec spec = ResponseSpec();
  spec.log_y = true;
  spec.steps = true;
  const std::string script = GnuplotScript(spec, "a.png", "a.svg");
  CHECK(script.find("set title \"Bit speed: the driller's setpoint\"") != std::string::npos);
  CHECK(script.find("axes x1y2") != std::string::npos);
  CHECK(script.find("set y2label \"motor torque [kN m]\"") != std::string::npos);
  CHECK(script.find("set logscale y\n") != std::string::npos);
  CHECK(script.find("$D0 using 1:2 with steps") != std::string::npos);  // "lines" drawn as steps.
  CHECK(script.find("noenhanced") != std::string::npos);
  CHECK(script.find("set output ARG1") != std::string::npos);  // The paths are arguments, not script text.
  CHECK(script.find("set output ARG2") != std::string::npos);
  CHECK(script.find("a.png") == std::string::npos);
  // A title too long for one line is broken at a space into lines of at most 110 characters.
  spec.title = std::string(100, 'a') + " " + std::string(30, 'b');
  CHECK(GnuplotScript(spec, "a.png", "").find("set title \"" + std::string(100, 'a') + "\".\"\\n\".\"" + std::string(30, 'b') + "\" font") !=
        std::string::npos);
}

TEST_CASE("GnuplotScript: decades as %g, whole-number and given x ticks, a scatter padded, the lower key outside", "[app]") {
  PlotSpec spec = ResponseSpec();
  spec.log_y = true;
  // "100.0000000" was gnuplot's own label of a decade.
  CHECK(GnuplotScript(spec, "a.png", "").find("set format y '%g'") != std::string::npos);
  // Under three decades, 2 and 5 of each decade labelled too (only 0.1 and 1 for 0.02 ... 8);
  // across more, the decades alone.
  PlotSpec ise{"ise", "case", "ISE", "", {{"ISE", {1, 2, 3}, {0.02, 8.0, 0.3}, "points"}}};
  ise.log_y = true;
  CHECK(GnuplotScript(ise, "a.png", "").find("set ytics add (0.02, 0.05, 0.2, 0.5, 2, 5)\n") != std::string::npos);
  ise.series[0].y = {1e-6, 8.0, 0.3};
  CHECK(GnuplotScript(ise, "a.png", "").find("set ytics add") == std::string::npos);
  PlotSpec cost{"cost", "iteration", "cost", "", {{"cost", {0, 1, 2, 3}, {4, 3, 2, 1}}}};
  cost.x_integer = true;
  const std::string whole = GnuplotScript(cost, "a.png", "");
  CHECK(whole.find("set xtics 1\nset format x '%.0f'") != std::string::npos);
  CHECK(whole.find("set mxtics") == std::string::npos);
  PlotSpec orders{"ise", "order", "ise", "", {{"m", {4, 6, 102}, {1, 2, 3}, "linespoints"}}};
  orders.log_x = true;
  orders.x_ticks = {4, 6, 102};
  const std::string ticked = GnuplotScript(orders, "a.png", "");
  CHECK(ticked.find("set xtics (4, 6, 102)") != std::string::npos);
  CHECK(ticked.find("set autoscale xfix") == std::string::npos);  // the padded range stands
  CHECK(ticked.find("set xrange [") != std::string::npos);
  // Named ticks (the scenarios of a robust tune), slanted; a label count other than the ticks' is refused.
  PlotSpec named{"ise", "scenario", "ise", "", {{"m", {1, 2}, {1, 2}, "points"}}};
  named.x_ticks = {1, 2};
  named.x_tick_labels = {"trip_p0", "trip \"300\""};
  CHECK(GnuplotScript(named, "a.png", "").find("set xtics (\"trip_p0\" 1, \"trip \\\"300\\\"\" 2) rotate by 30 right") !=
        std::string::npos);
  named.x_tick_labels.pop_back();
  CHECK_THROWS_AS(GnuplotScript(named, "a.png", ""), std::invalid_argument);
  // A fixed x range (a map's view beyond its limits' box) replaces the data's.
  PlotSpec map{"map", "WOB", "rpm", "", {{"box", {5, 80}, {10, 400}}}};
  map.x_range = std::pair{4.0, 83.0};
  const std::string mapped = GnuplotScript(map, "a.png", "");
  CHECK(mapped.find("set xrange [4:83]") != std::string::npos);
  CHECK(mapped.find("set autoscale xfix") == std::string::npos);
  map.x_range = std::pair{83.0, 4.0};
  CHECK_THROWS_AS(GnuplotScript(map, "a.png", ""), std::invalid_argument);
  // Millions in one notation (2e+06 beside 800000 on one axis before).
  PlotSpec millions{"rock", "t", "Pa", "", {{"eps", {0, 1, 2}, {1e6, 2e6, 5e5}}}};
  CHECK(GnuplotScript(millions, "a.png", "").find("set format y '%.1e'") != std::string::npos);
  // Ticks from 5e-5 to 1.5e-4, across the 1e-4 where %g starts an exponent: one notation (5e-05
  // beside 0.00015 before), as from 0 to 1.5e-4; from 1.1e-4 to 1.4e-4 %g writes every tick alike.
  PlotSpec straddle{"cost", "t", "J", "", {{"J", {0, 1, 2}, {5e-5, 1e-4, 1.5e-4}}}};
  CHECK(GnuplotScript(straddle, "a.png", "").find("set format y '%.1e'") != std::string::npos);
  straddle.series[0].y = {0.0, 1e-4, 1.5e-4};
  CHECK(GnuplotScript(straddle, "a.png", "").find("set format y '%.1e'") != std::string::npos);
  straddle.series[0].y = {1.1e-4, 1.25e-4, 1.4e-4};
  CHECK(GnuplotScript(straddle, "a.png", "").find("set format y '% .3h'") != std::string::npos);
  PlotSpec scatter{"eig", "re", "im", "", {{"e", {-1, -2}, {1, -1}, "points"}}};
  CHECK(GnuplotScript(scatter, "a.png", "").find("set offsets graph 0.03, graph 0.03") != std::string::npos);
  PlotSpec two = ResponseSpec();
  two.series.push_back({"error", {0, 1}, {0, 1}});
  two.series.back().axis = PlotAxis::kLower;
  two.lower_label = "error";
  const std::string panels = GnuplotScript(two, "a.png", "");
  CHECK(panels.find("set key inside") == std::string::npos);  // an opaque key hid the error trace
  CHECK(panels.find("set key outside below center horizontal samplen 2") != std::string::npos);
}

TEST_CASE("DecimationIndices keeps the envelope, the spikes and the end points", "[app]") {
  const std::size_t budget = MaxLinePoints(kPlotWidthPx);
  CHECK(budget == 2402);  // 1200 px: a minimum and a maximum per pixel column, and the two ends.
  const std::size_t n = 1000000;
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(1e-4 * static_cast<double>(i));
  const std::size_t up = 123457, down = 876543;
  y[up] = 50.0;    // One-sample spikes, far narrower than a bucket (~833 samples).
  y[down] = -50.0;
  // A gap of three buckets: at least one whole bucket has no finite value and keeps a NaN.
  for (std::size_t i = 500000; i < 502500; ++i) y[i] = std::numeric_limits<double>::quiet_NaN();

  const std::vector<std::size_t> kept = DecimationIndices(y, budget);
  CHECK(kept.size() <= budget);
  CHECK(kept.size() > budget / 2);
  CHECK(kept.front() == 0);
  CHECK(kept.back() == n - 1);
  CHECK(std::is_sorted(kept.begin(), kept.end()));
  CHECK(std::adjacent_find(kept.begin(), kept.end()) == kept.end());  // Strictly increasing.
  CHECK(std::find(kept.begin(), kept.end(), up) != kept.end());
  CHECK(std::find(kept.begin(), kept.end(), down) != kept.end());
  CHECK(std::any_of(kept.begin(), kept.end(), [&](std::size_t i) { return std::isnan(y[i]); }));

  // Short series are passed through unchanged.
  const std::vector<double> short_series = {3.0, 1.0, 2.0};
  CHECK(DecimationIndices(short_series, budget) == std::vector<std::size_t>{0, 1, 2});
  CHECK(DecimationIndices(std::vector<double>(budget, 1.0), budget).size() == budget);
  CHECK_THROWS_AS(DecimationIndices(std::vector<double>(10, 1.0), 3), std::invalid_argument);
}

TEST_CASE("DecimationIndices keeps a one-sample spike at every length and position", "[app]") {
  const std::size_t budget = MaxLinePoints(kPlotWidthPx);
  const std::size_t n = GENERATE(2403, 2404, 4801, 10007, 99991, 1000003);
  const int sign = GENERATE(1, -1);
  // Near both ends, at bucket-sized strides and at odd places in between.
  for (std::size_t at : {std::size_t{1}, std::size_t{2}, n / 3, n / 2, n / 2 + 1, (7 * n) / 9, n - 3, n - 2}) {
    // A noisy signal, so that every bucket has its own extremes the spike must beat.
    std::vector<double> y(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(0.01 * static_cast<double>(i)) + 0.1 * std::sin(7.3 * i);
    y[at] = sign * 3.0;
    const std::vector<std::size_t> kept = DecimationIndices(y, budget);
    INFO("n = " << n << ", spike at " << at);
    CHECK(kept.size() <= budget);
    CHECK(std::find(kept.begin(), kept.end(), at) != kept.end());
  }
}

TEST_CASE("DecimationIndices: every pixel column's extremes are drawn within one column", "[app]") {
  // The property the budget is chosen for, checked against the pixel grid rather than against
  // the buckets: map sample i to column floor(i W / n); the kept samples of columns c-1..c+1 reach
  // the minimum and the maximum of all samples of column c.
  const int width = GENERATE(300, kPlotWidthPx);
  const std::size_t n = GENERATE(5000, 123457);
  std::vector<double> y(n);
  std::uint32_t state = 12345;
  for (double& v : y) {  // A deterministic random walk: extremes anywhere.
    state = state * 1664525u + 1013904223u;
    v = (state >> 8) * (1.0 / 16777216.0) - 0.5;
  }
  const std::vector<std::size_t> kept = DecimationIndices(y, MaxLinePoints(width));
  REQUIRE(kept.size() <= MaxLinePoints(width));
  const auto column = [&](std::size_t i) { return static_cast<int>(i * static_cast<std::size_t>(width) / n); };
  std::vector<double> all_lo(width, 1e9), all_hi(width, -1e9), kept_lo(width, 1e9), kept_hi(width, -1e9);
  for (std::size_t i = 0; i < n; ++i) {
    all_lo[column(i)] = std::min(all_lo[column(i)], y[i]);
    all_hi[column(i)] = std::max(all_hi[column(i)], y[i]);
  }
  for (std::size_t i : kept) {
    kept_lo[column(i)] = std::min(kept_lo[column(i)], y[i]);
    kept_hi[column(i)] = std::max(kept_hi[column(i)], y[i]);
  }
  int misses = 0;
  for (int c = 0; c < width; ++c) {
    double lo = kept_lo[c], hi = kept_hi[c];
    if (c > 0) lo = std::min(lo, kept_lo[c - 1]), hi = std::max(hi, kept_hi[c - 1]);
    if (c + 1 < width) lo = std::min(lo, kept_lo[c + 1]), hi = std::max(hi, kept_hi[c + 1]);
    misses += lo > all_lo[c] || hi < all_hi[c];
  }
  CHECK(misses == 0);
}

TEST_CASE("GnuplotScript sends a line series at most 2 points per pixel column, a scatter more", "[app]") {
  PlotSpec spec;
  spec.title = "long";
  PlotSeries line{"line", {}, {}};
  PlotSeries scatter{"scatter", {}, {}, "dots"};
  for (int i = 0; i < 200000; ++i) {
    line.x.push_back(i);
    line.y.push_back(std::sin(0.001 * i));
    scatter.x.push_back(i);
    scatter.y.push_back(std::cos(0.001 * i));
  }
  spec.series = {line, scatter};
  const std::string script = GnuplotScript(spec, "a.png", "");
  const auto rows = [&](const std::string& block) {
    const std::size_t begin = script.find(block + " << EOD\n");
    REQUIRE(begin != std::string::npos);
    const std::size_t end = script.find("EOD\n", begin + block.size() + 8);
    return static_cast<std::size_t>(std::count(script.begin() + begin, script.begin() + end, '\n')) - 1;
  };
  CHECK(rows("$D0") <= MaxLinePoints(kPlotWidthPx));
  CHECK(rows("$D0") > kPlotWidthPx);
  CHECK(PlotPointBudget(spec.series[1]) == kMaxScatterPoints);
  CHECK(rows("$D1") <= kMaxScatterPoints);
  CHECK(rows("$D1") > kMaxScatterPoints / 2);
  CHECK(script.find("size 1200,700") != std::string::npos);
  CHECK(script.find("set terminal svg") == std::string::npos);  // Only the format asked for.
}

TEST_CASE("PlotFormats: the --plots values round-trip, anything else is refused", "[app]") {
  for (PlotFormats f : {PlotFormats::kPng, PlotFormats::kSvg, PlotFormats::kAll, PlotFormats::kNone}) {
    CHECK(ParsePlotFormats(ToString(f)) == f);
  }
  CHECK(ToString(PlotFormats::kAll) == "all");
  CHECK_FALSE(ParsePlotFormats("jpg").has_value());
  CHECK_FALSE(ParsePlotFormats("PNG").has_value());
  CHECK_FALSE(ParsePlotFormats("").has_value());
  CHECK(WritesPng(PlotFormats::kAll));
  CHECK(WritesSvg(PlotFormats::kAll));
  CHECK_FALSE(WritesSvg(PlotFormats::kPng));
  CHECK_FALSE(WritesPng(PlotFormats::kSvg));
  CHECK_FALSE(WritesPng(PlotFormats::kNone));
  CHECK_FALSE(WritesSvg(PlotFormats::kNone));
}

TEST_CASE("StartPlot renders several figures at once, Wait puts each in place", "[app]") {
  if (!IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  testing::TempDir tmp;
  std::vector<PendingPlot> plots;
  for (int i = 0; i < 3; ++i) {
    plots.push_back(StartPlot(ResponseSpec(), tmp.path() / ("f" + std::to_string(i) + ".png"), ""));
    CHECK(plots.back().pending());
  }
  for (PendingPlot& p : plots) {
    p.Wait();
    CHECK_FALSE(p.pending());
    p.Wait();  // A second Wait does nothing.
  }
  CHECK(testing::Entries(tmp.path()) == std::vector<std::string>{"f0.png", "f1.png", "f2.png"});
  for (const char* f : {"f0.png", "f1.png", "f2.png"}) {
    CHECK(testing::ReadFile(tmp.path() / f).substr(1, 3) == "PNG");
  }
}

TEST_CASE("A PendingPlot dropped without Wait leaves no file and no child process", "[app]") {
  if (!IsGnuplotAvailable()) {
    DERRICK_SKIP("gnuplot is not on PATH");
  }
  testing::TempDir tmp;
  {
    PendingPlot p = StartPlot(ResponseSpec(), tmp.path() / "a.png", tmp.path() / "a.svg");
    PendingPlot moved = std::move(p);
    CHECK_FALSE(p.pending());
    CHECK(moved.pending());
  }
  CHECK(testing::Entries(tmp.path()).empty());
  // The child was reaped: this process has no child left (not even a zombie).
  CHECK(::waitpid(-1, nullptr, WNOHANG) == -1);
  CHECK(errno == ECHILD);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("GnuplotScript: an error trace in the lower panel, references on top, ticks that tell a small span apart",
          "[app]") {
  PlotSpec spec;
  spec.title = "response";
  spec.x_label = "time [s]";
  spec.y_label = "speed [m/s]";
  spec.lower_label = "error [m/s]";
  PlotSeries ref{"reference", {0, 1, 2}, {0.648744, 0.648745, 0.648746}};
  ref.dashed = true;
  spec.series.push_back(ref);
  spec.series.push_back({"measured", {0, 1, 2}, {0.648744, 0.6487445, 0.648746}});
  PlotSeries err{"error", {0, 1, 2}, {0.0, 5e-7, 0.0}};
  err.axis = PlotAxis::kLower;
  spec.series.push_back(err);
  const std::string script = GnuplotScript(spec, "a.png", "");
  // Two panels, the lower with its own label, the x label under it only.
  CHECK(script.find("set multiplot") != std::string::npos);
  CHECK(script.find("unset multiplot") != std::string::npos);
  CHECK(script.find("\"error [m/s]\"") != std::string::npos);
  const size_t lower = script.find("set origin 0,0\n");
  REQUIRE(lower != std::string::npos);
  CHECK(script.find("$D2 using", lower) != std::string::npos);  // the error is plotted in the lower panel
  CHECK(script.find("$D2 using") > lower);
  // The reference ($D0, dashed) is drawn after the measured signal ($D1), on top of it.
  CHECK(script.find("$D0 using") > script.find("$D1 using"));
  // Span 2e-6 at 0.65: default ticks would all print 0.648744; fixed decimals to the tick step's
  // (4e-7: 7 decimals), the same on every tick (%g dropped a round tick's zeros).
  CHECK(script.find("set format y '%.7f'") != std::string::npos);
  // Span 3e-5 at 1.4e-4 (a cost that falls by a fifth): ticks 5e-6 apart need 3 digits, which
  // gnuplot's "% h" without a precision does not give (1.25e-4 and 1.3e-4 both print 0.00013).
  PlotSpec cost;
  cost.series.push_back({"cost", {0, 1, 2}, {1.4e-4, 1.2e-4, 1.1e-4}});
  CHECK(GnuplotScript(cost, "c.png", "").find("set format y '% .3h'") != std::string::npos);
  // Torques of 1e5 N.m: as many digits as the integer part (98100, not 9.81e4).
  PlotSpec torque;
  torque.series.push_back({"torque", {0, 1, 2}, {9.5e4, 9.8e4, 1.0e5}});
  CHECK(GnuplotScript(torque, "t.png", "").find("set format y '% .6h'") != std::string::npos);
  // A render succeeds (gnuplot accepts the script).
  if (!IsGnuplotAvailable()) return;
  testing::TempDir tmp;
  RenderPlot(spec, tmp.path() / "two_panels.png", "");
  CHECK(std::filesystem::file_size(tmp.path() / "two_panels.png") > 1000);
}

TEST_CASE("GnuplotScript: pinned colours and markers, and a fixed y range that the lower panel does not inherit",
          "[app]") {
  PlotSpec spec;
  spec.title = "phases";
  spec.x_label = "time [s]";
  spec.y_label = "phase [1]";
  spec.lower_label = "difference [1]";
  spec.y_range = std::pair{-0.3, 2.3};
  PlotSeries phase{"phase", {0, 1, 2}, {2, 2, 2}};
  phase.colour = PlotColour::kRed;  // pinned: palette entry 2 although it is series 0
  PlotSeries mark{"optimum", {1}, {2}, "points"};
  mark.colour = PlotColour::kBlack;
  mark.marker = PlotMarker::kFilledDiamond;
  mark.marker_size = 2.5;
  PlotSeries lower{"difference", {0, 1, 2}, {0, 1, 0}};
  lower.axis = PlotAxis::kLower;  // colour by its index: palette entry 3
  spec.series = {phase, mark, lower};
  const std::string script = GnuplotScript(spec, "a.png", "");
  CHECK(script.find("$D0 using 1:2 with lines lt 2 ") != std::string::npos);
  CHECK(script.find("$D1 using 1:2 with points lt 1 lc rgb '#000000' pt 13 ps 2.5 ") != std::string::npos);
  CHECK(script.find("$D2 using 1:2 with lines lt 3 ") != std::string::npos);
  const size_t range = script.find("set yrange [-0.3:2.3]\n"), lower_panel = script.find("set origin 0,0\n");
  REQUIRE(range != std::string::npos);
  REQUIRE(lower_panel != std::string::npos);
  CHECK(range < script.find("$D0 using"));
  CHECK(script.find("set autoscale y\n", lower_panel) < script.find("$D2 using"));
  if (!IsGnuplotAvailable()) return;
  testing::TempDir tmp;
  RenderPlot(spec, tmp.path() / "pinned.png", "");
  CHECK(std::filesystem::file_size(tmp.path() / "pinned.png") > 1000);
}

TEST_CASE("GnuplotScript: small multiples share one y range, each series in its panel, x labels under the last only", "[app]") {
  PlotSpec spec;
  spec.title = "errors";
  spec.x_label = "time [s]";
  spec.y_label = "error [m/s]";
  spec.panel_labels = {"CPID", "ADRC", "FEL1"};
  PlotSeries a{"", {0, 1, 2}, {0, 1, 0}}, b{"", {0, 1, 2}, {0, -3, 0}}, c{"", {0, 1, 2}, {0, 0.5, 0}};
  b.panel = 1;
  c.panel = 2;
  spec.series = {a, b, c};
  const std::string script = GnuplotScript(spec, "a.png", "");
  // One range over every panel: [-3, 1] padded by 8 % of the span of 4.
  CHECK(script.find("set yrange [-3.32:1.32]\n") != std::string::npos);
  // Two to four ticks within the values, none at the padded edges: -2 and 0 (5 and 4 give one, 2 gives two).
  CHECK(script.find("set ytics -2, 2, 0 mirror") != std::string::npos);
  // The panels top to bottom, each from its margins on.
  const size_t p0 = script.find("set tmargin at screen"), p1 = script.find("set tmargin at screen", p0 + 1),
               p2 = script.find("set tmargin at screen", p1 + 1);
  REQUIRE(p2 != std::string::npos);
  CHECK(script.find("set tmargin at screen", p2 + 1) == std::string::npos);
  const std::string first = script.substr(p0, p1 - p0), second = script.substr(p1, p2 - p1), last = script.substr(p2);
  CHECK(first.find("\"CPID\"") != std::string::npos);
  CHECK(second.find("\"ADRC\"") != std::string::npos);
  CHECK(last.find("\"FEL1\"") != std::string::npos);
  // Each panel's plot command draws its own series and no other.
  CHECK(first.find("$D0 using") != std::string::npos);
  CHECK(first.find("$D1 using") == std::string::npos);
  CHECK(second.find("$D1 using") != std::string::npos);
  CHECK(second.find("$D2 using") == std::string::npos);
  CHECK(last.find("$D2 using") != std::string::npos);
  // The x label and tick labels under the last panel; the y label beside the middle one.
  CHECK(first.find("set format x ''") != std::string::npos);
  CHECK(last.find("set xlabel \"time [s]\"") != std::string::npos);
  CHECK(second.find("set ylabel \"error [m/s]\"") != std::string::npos);
  CHECK(first.find("set ylabel \"error [m/s]\"") == std::string::npos);
  // Each panel on its own range (panel_own_y_range), in its own part of the script.
  PlotSpec own = spec;
  own.panel_own_y_range = true;
  const std::string owned = GnuplotScript(own, "a.png", "");
  const size_t o1 = owned.find("set yrange [-0.08:1.08]"), o2 = owned.find("set yrange [-3.24:0.24]"),
               o3 = owned.find("set yrange [-0.04:0.54]");
  REQUIRE(o3 != std::string::npos);
  CHECK(o1 < o2);
  CHECK(o2 < o3);
  CHECK(owned.find("set yrange [-3.32:1.32]") == std::string::npos);
  // A series outside the panels, on another axis, or a log y axis is refused.
  PlotSpec bad = spec;
  bad.series[2].panel = 3;
  CHECK_THROWS_AS(GnuplotScript(bad, "a.png", ""), std::invalid_argument);
  bad = spec;
  bad.series[0].axis = PlotAxis::kLower;
  CHECK_THROWS_AS(GnuplotScript(bad, "a.png", ""), std::invalid_argument);
  bad = spec;
  bad.log_y = true;
  CHECK_THROWS_AS(GnuplotScript(bad, "a.png", ""), std::invalid_argument);
  if (!IsGnuplotAvailable()) return;
  testing::TempDir tmp;
  RenderPlot(spec, tmp.path() / "panels.png", "");
  CHECK(std::filesystem::file_size(tmp.path() / "panels.png") > 1000);
}

TEST_CASE("GnuplotScript: two y axes whose values reach zero draw both zeros at one height, others autoscale", "[app]") {
  PlotSpec spec{"wob and torque", "time [s]", "wob [N]", "torque [N.m]", {}};
  PlotSeries left{"wob", {0, 1, 2}, {0, 10, 5}}, right{"torque", {0, 1, 2}, {-1, 1, 0}};
  right.axis = PlotAxis::kY2;
  spec.series = {left, right};
  // Padded by 5 %: wob [-0.5, 10.5] (zero at 4.8 % of the height), torque [-1.1, 1.1] (at 50 %):
  // both at 50 %, the wob's frame the smallest that holds it.
  const std::string aligned = GnuplotScript(spec, "a.png", "");
  CHECK(aligned.find("set yrange [-10.5:10.5]\nset y2range [-1.1:1.1]\n") != std::string::npos);
  // A constant zero (the WOB off bottom) takes the other axis's zero: torque [0, 1] padded to [-0.05, 1.05].
  spec.series[0].y = {0, 0, 0};
  spec.series[1].y = {0, 1, 0.5};
  const std::string constant = GnuplotScript(spec, "a.png", "");
  const double zero = 0.05 / 1.1;
  std::string expected = "set yrange [";
  AppendNumber(expected, -zero, 10);
  expected += ":";
  AppendNumber(expected, 1.0 - zero, 10);
  expected += "]\nset y2range [-0.05:1.05]\n";
  CHECK(constant.find(expected) != std::string::npos);
  // Values that stay off zero on one axis: no alignment; the left axis autoscales, the right one
  // is padded by 5 % as gnuplot pads the left (its offsets leave y2 on the data).
  spec.series[0].y = {5, 10, 7};
  const std::string apart = GnuplotScript(spec, "a.png", "");
  CHECK(apart.find("set yrange") == std::string::npos);
  CHECK(apart.find("set y2range [-0.05:1.05]\n") != std::string::npos);
  // A small input sine beside a negative output: aligned, the sine would fill a tenth of the frame
  // at its top; not aligned, the sine padded off the frames.
  spec.series[0].y = {-0.1, -0.05, 0.0};
  spec.series[1].y = {-0.005, 0.005, 0.0};
  const std::string sine = GnuplotScript(spec, "a.png", "");
  CHECK(sine.find("set yrange") == std::string::npos);
  CHECK(sine.find("set y2range [-0.0055:0.0055]\n") != std::string::npos);
}

}  // namespace
}  // namespace derrick::app

namespace derrick::app {
namespace {

TEST_CASE("CategoryFigure: a log axis across a decade, a linear one from zero within it, names on the ticks", "[app]") {
  // Three ISEs 0.8 % apart (the ADRC's observer orders): from zero, not filling the height as a ranking.
  const PlotSpec near = CategoryFigure("ise", "case", "ISE", {"a", "b", "c"}, {{"ISE", {1.6249e-5, 1.6381e-5, 1.63e-5}}});
  CHECK_FALSE(near.log_y);
  REQUIRE(near.y_range);
  CHECK(near.y_range->first == 0.0);
  CHECK(near.y_range->second == Approx(1.08 * 1.6381e-5));
  CHECK(near.x_tick_labels == std::vector<std::string>{"a", "b", "c"});
  // Five decades (Table 9.1's best and worst controllers): logarithmic, a quarter decade beyond.
  const PlotSpec wide = CategoryFigure("ise", "case", "ISE", {"a", "b"}, {{"ISE", {4e-9, 4e-4}}});
  CHECK(wide.log_y);
  REQUIRE(wide.y_range);
  CHECK(wide.y_range->first == Approx(4e-9 / std::pow(10.0, 0.25)));
  // A negative value: linear, autoscaled.
  CHECK_FALSE(CategoryFigure("d", "case", "change", {"a", "b"}, {{"d", {-1.0, 2.0}}}).y_range);
  CHECK_THROWS_AS(CategoryFigure("ise", "case", "ISE", {"a", "b"}, {{"ISE", {1.0}}}), std::invalid_argument);
}

}  // namespace
}  // namespace derrick::app
