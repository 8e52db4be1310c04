#include "support/contour.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace derrick::app {

PlotSeries ContourLine(const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<std::vector<double>>& z, double level, const std::string& label) {
  PlotSeries out;
  out.label = label;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // The point on the cell edge from corner a to corner b where z crosses the level.
  auto cross = [&](double xa, double ya, double za, double xb, double yb, double zb) {
    const double t = (level - za) / (zb - za);
    return std::pair<double, double>{xa + t * (xb - xa), ya + t * (yb - ya)};
  };
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    for (size_t j = 0; j + 1 < y.size(); ++j) {
      // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
      const double cx[4] = {x[i], x[i + 1], x[i + 1], x[i]};
      const double cy[4] = {y[j], y[j], y[j + 1], y[j + 1]};
      const double cz[4] = {z[i][j], z[i + 1][j], z[i + 1][j + 1], z[i][j + 1]};
      bool finite = true;
      for (double v : cz) finite = finite && std::isfinite(v);
      if (!finite) continue;
      std::vector<std::pair<double, double>> points;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        const bool above_a = cz[a] >= level, above_b = cz[b] >= level;
        if (above_a != above_b) points.push_back(cross(cx[a], cy[a], cz[a], cx[b], cy[b], cz[b]));
      }
      // Two crossings: one segment; four (a saddle): the two segments pairing adjacent edges.
      for (size_t p = 0; p + 1 < points.size(); p += 2) {
        out.x.push_back(points[p].first), out.y.push_back(points[p].second);
        out.x.push_back(points[p + 1].first), out.y.push_back(points[p + 1].second);
        out.x.push_back(nan), out.y.push_back(nan);
      }
    }
  }
  return out;
}

std::vector<double> RoundLevels(const std::vector<std::vector<double>>& z, int count) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& row : z) {
    for (double v : row) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (!(hi > lo) || count < 1) return {};
  const double raw = (hi - lo) / count, power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  }
  std::vector<double> levels;
  for (double v = std::ceil(lo / step) * step; v < hi; v += step) {
    if (v > lo) levels.push_back(v);
  }
  return levels;
}

}  // namespace derrick::app
