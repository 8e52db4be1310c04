#include "support/plot.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "temp_dir.h"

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

// Sets PATH for one scope and restores it.
class ScopedPath final {
 public:
  explicit ScopedPath(const std::string& value) {
    if (const char* old = std::getenv("PATH")) old_ = old;
    setenv("PATH", value.c_str(), 1);
  }
  ~ScopedPath() {
    if (old_) {
      setenv("PATH", old_->c_str(), 1);
    } else {
      unsetenv("PATH");
    }
  }

 private:
  std::optional<std::string> old_;
};

TEST_CASE("RenderPlot writes a PNG and an SVG with the labels", "[app]") {
  if (!IsGnuplotAvailable()) {
    WARN("gnuplot is not on PATH; skipping the rendering test");
    return;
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
    WARN("gnuplot is not on PATH; skipping the rendering test");
    return;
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
    WARN("gnuplot is not on PATH; skipping the rendering test");
    return;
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
  CHECK_THROWS_AS(RenderPlot(spec, png, ""), std::invalid_argument);
  CHECK(testing::Entries(tmp.path()).empty());
}

TEST_CASE("GnuplotScript: escaping, second axis, log scale and step style", "[app]") {
  CHECK(GnuplotQuote("driller's \"setpoint\"\nline") == "'driller''s \"setpoint\" line'");
  PlotSpec spec = ResponseSpec();
  spec.log_y = true;
  spec.steps = true;
  const std::string script = GnuplotScript(spec, "a.png", "a.svg");
  CHECK(script.find("set title 'Bit speed: the driller''s setpoint'") != std::string::npos);
  CHECK(script.find("axes x1y2") != std::string::npos);
  CHECK(script.find("set y2label 'motor torque [kN m]'") != std::string::npos);
  CHECK(script.find("set logscale y\n") != std::string::npos);
  CHECK(script.find("$D0 using 1:2 with steps") != std::string::npos);  // "lines" drawn as steps.
  CHECK(script.find("noenhanced") != std::string::npos);
  CHECK(script.find("set output 'a.png'") != std::string::npos);
  CHECK(script.find("set output 'a.svg'") != std::string::npos);
}

TEST_CASE("DecimationIndices keeps the envelope, the spikes and the end points", "[app]") {
  const std::size_t n = 1000000;
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = std::sin(1e-4 * static_cast<double>(i));
  const std::size_t up = 123457, down = 876543;
  y[up] = 50.0;    // One-sample spikes, narrower than any bucket.
  y[down] = -50.0;
  for (std::size_t i = 500000; i < 500200; ++i) y[i] = std::numeric_limits<double>::quiet_NaN();

  const std::vector<std::size_t> kept = DecimationIndices(y, kMaxPlotPoints);
  CHECK(kept.size() <= kMaxPlotPoints);
  CHECK(kept.size() > kMaxPlotPoints / 2);
  CHECK(kept.front() == 0);
  CHECK(kept.back() == n - 1);
  CHECK(std::is_sorted(kept.begin(), kept.end()));
  CHECK(std::adjacent_find(kept.begin(), kept.end()) == kept.end());  // Strictly increasing.
  CHECK(std::find(kept.begin(), kept.end(), up) != kept.end());
  CHECK(std::find(kept.begin(), kept.end(), down) != kept.end());
  // The 200-sample gap spans at least one whole bucket (~100 samples), which keeps a NaN.
  CHECK(std::any_of(kept.begin(), kept.end(), [&](std::size_t i) { return std::isnan(y[i]); }));

  // Short series are passed through unchanged.
  const std::vector<double> short_series = {3.0, 1.0, 2.0};
  CHECK(DecimationIndices(short_series, kMaxPlotPoints) == std::vector<std::size_t>{0, 1, 2});
}

}  // namespace
}  // namespace derrick::app
