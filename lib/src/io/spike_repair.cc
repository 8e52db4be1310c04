#include "derrick/io/spike_repair.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "derrick/input_error.h"
#include "derrick/number_format.h"

namespace derrick::io {
namespace {

// Hampel's identifier: |x_i − median| > threshold·1.4826·MAD over ±window samples.
std::vector<bool> HampelOutliers(const std::vector<double>& x, double threshold, int window) {
  const int n = static_cast<int>(x.size());
  std::vector<bool> out(n, false);
  std::vector<double> w, dev;
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - window), hi = std::min(n - 1, i + window);
    w.assign(x.begin() + lo, x.begin() + hi + 1);
    const size_t mid = w.size() / 2;
    std::nth_element(w.begin(), w.begin() + mid, w.end());
    const double median = w[mid];
    dev.resize(w.size());
    for (size_t k = 0; k < w.size(); ++k) dev[k] = std::abs(w[k] - median);
    std::nth_element(dev.begin(), dev.begin() + mid, dev.end());
    const double sigma = 1.4826 * dev[mid];
    out[i] = sigma > 0 && std::abs(x[i] - median) > threshold * sigma;
  }
  return out;
}

struct Run {
  int first, last;  // flagged rows
  int a, b;         // the segment to replace
  double sign;      // +1: the spike goes up, −1: down
};

// The straight line between the outer neighbours of [a, b], shifted to keep Σ x over [a, b].
std::vector<double> AreaPreservingFill(const std::vector<double>& x, int a, int b) {
  const int n = static_cast<int>(x.size());
  const int len = b - a + 1;
  const double sum = std::accumulate(x.begin() + a, x.begin() + b + 1, 0.0);
  double left = a > 0 ? x[a - 1] : NAN, right = b + 1 < n ? x[b + 1] : NAN;
  if (std::isnan(left)) left = std::isnan(right) ? sum / len : right;
  if (std::isnan(right)) right = left;
  std::vector<double> fill(len);
  double line_sum = 0;
  for (int i = 0; i < len; ++i) {
    fill[i] = left + (right - left) * (i + 1) / (len + 1);
    line_sum += fill[i];
  }
  const double shift = (sum - line_sum) / len;
  for (double& v : fill) v += shift;
  return fill;
}

}  // namespace

SpikeRepairReport RepairSpikes(std::vector<double>& x, const SpikeRepairOptions& o) {
  if (!(o.below < o.above)) {
    throw InputError("spike repair: below (" + FormatNumber(o.below, 6) + ") must be less than above (" +
                     FormatNumber(o.above, 6) + ")");
  }
  if (!(o.threshold >= 0) || !std::isfinite(o.threshold)) throw InputError("spike repair: threshold must be >= 0");
  if (o.window < 1 || o.max_spread < 1) throw InputError("spike repair: window and max_spread must be >= 1");
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("spike repair: sample " + std::to_string(i) + " is not finite (handle the nulls first)");
    }
  }
  std::vector<bool> flagged(n, false);
  if (o.threshold > 0) flagged = HampelOutliers(x, o.threshold, o.window);
  for (int i = 0; i < n; ++i) flagged[i] = flagged[i] || x[i] < o.below || x[i] > o.above;

  SpikeRepairReport report;
  std::vector<Run> runs;
  for (int i = 0; i < n;) {
    if (!flagged[i]) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && flagged[j + 1]) ++j;
    report.flagged_samples += j - i + 1;
    // The direction of the excursion: from the mean of the outer neighbours to the run's extreme.
    const double base = 0.5 * ((i > 0 ? x[i - 1] : x[j + 1 < n ? j + 1 : j]) + (j + 1 < n ? x[j + 1] : x[i > 0 ? i - 1 : i]));
    double up = -INFINITY, down = INFINITY;
    for (int k = i; k <= j; ++k) up = std::max(up, x[k]), down = std::min(down, x[k]);
    const double sign = up - base > base - down ? 1.0 : -1.0;
    // Widened to the shoulders: while the signal keeps moving towards the spike.
    int a = i, b = j;
    while (a >= 2 && sign * (x[a - 1] - x[a - 2]) > 0) --a;
    while (b + 2 < n && sign * (x[b + 1] - x[b + 2]) > 0) ++b;
    runs.push_back({i, j, a, b, sign});
    i = j + 1;
  }
  // Overlapping segments become one.
  std::vector<Run> merged;
  for (const Run& r : runs) {
    if (!merged.empty() && r.a <= merged.back().b + 1) {
      merged.back().last = r.last;
      merged.back().b = std::max(merged.back().b, r.b);
    } else {
      merged.push_back(r);
    }
  }
  auto in_range = [&](const std::vector<double>& f) {
    for (double v : f) {
      if (v < o.below || v > o.above) return false;
    }
    return true;
  };
  // Widen each segment symmetrically until its fill stays in range; a segment that reaches its
  // neighbour absorbs it (the neighbour's fill already has its area, so the union's sum is still
  // the raw one).
  const std::vector<double> raw = x;
  std::vector<Run> done;
  std::vector<bool> done_in_range;
  for (size_t next = 0; next < merged.size();) {
    Run r = merged[next++];
    std::vector<double> fill = AreaPreservingFill(x, r.a, r.b);
    while (!in_range(fill) && r.b - r.a + 1 < o.max_spread) {
      const bool left = r.a > 0, right = r.b + 1 < n;
      if (!left && !right) break;
      if (left) {
        --r.a;
        if (!done.empty() && r.a <= done.back().b) {
          r.a = done.back().a;
          r.first = done.back().first;
          done.pop_back();
          done_in_range.pop_back();
        }
      }
      if (right) {
        ++r.b;
        if (next < merged.size() && r.b >= merged[next].a) {
          r.b = std::max(r.b, merged[next].b);
          r.last = merged[next].last;
          ++next;
        }
      }
      fill = AreaPreservingFill(x, r.a, r.b);
    }
    std::copy(fill.begin(), fill.end(), x.begin() + r.a);
    done.push_back(r);
    done_in_range.push_back(in_range(fill));
  }
  for (size_t i = 0; i < done.size(); ++i) {
    const Run& r = done[i];
    SpikeSegment seg{r.a, r.b, r.first, r.last, 0.0,
                     std::vector<double>(raw.begin() + r.a, raw.begin() + r.b + 1),
                     std::vector<double>(x.begin() + r.a, x.begin() + r.b + 1), {}};
    double worst = -1;
    for (int k = r.first; k <= r.last; ++k) {
      const double d = std::abs(raw[k] - x[k]);
      if (d > worst) worst = d, seg.extreme = raw[k];
    }
    report.repaired_samples += r.b - r.a + 1;
    report.out_of_range += done_in_range[i] ? 0 : 1;
    report.segments.push_back(std::move(seg));
  }
  return report;
}

SpikeRepairReport RepairSpikes(Dataset& data, const std::string& channel, const SpikeRepairOptions& options) {
  Channel& c = data.Find(channel);
  SpikeRepairReport r;
  try {
    r = RepairSpikes(c.values, options);
  } catch (const InputError& e) {
    throw InputError(data.source + ": channel '" + channel + "': " + e.what());
  }
  r.channel = channel;
  for (SpikeSegment& s : r.segments) s.index.assign(data.index.begin() + s.first, data.index.begin() + s.last + 1);
  return r;
}

}  // namespace derrick::io
