#include "derrick/io/preprocessing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/io/text.h"

namespace derrick::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Above this a grid is almost certainly a step in the wrong unit (mm instead of m), and would
// exhaust memory before failing anywhere more helpful.
constexpr double kMaxGridRows = 1e8;


// Positions of the named channels (all when `names` is empty); Find throws for an unknown name.
std::vector<size_t> Selected(const Dataset& data, const std::vector<std::string>& names) {
  std::vector<size_t> out;
  if (names.empty()) {
    for (size_t k = 0; k < data.channels.size(); ++k) out.push_back(k);
    return out;
  }
  for (const std::string& name : names) {
    data.Find(name);
    out.push_back(static_cast<size_t>(data.IndexOf(name)));
  }
  return out;
}

// The dataset with only the rows where keep[i], same channels and metadata.
Dataset KeepRows(const Dataset& data, const std::vector<bool>& keep) {
  Dataset out = data;
  out.index.clear();
  for (Channel& c : out.channels) c.values.clear();
  for (size_t i = 0; i < data.rows(); ++i) {
    if (!keep[i]) continue;
    out.index.push_back(data.index[i]);
    for (size_t k = 0; k < data.channels.size(); ++k) out.channels[k].values.push_back(data.channels[k].values[i]);
  }
  return out;
}

std::string IndexRange(const Dataset& data) {
  if (data.rows() == 0) return "no rows";
  return data.index_name + " from " + FormatNumber(data.index.front()) + " to " + FormatNumber(data.index.back()) +
         " " + data.index_unit;
}

}  // namespace

Dataset SelectSegment(const Dataset& data, double from, double to) {
  data.Validate();
  if (std::isnan(from) || std::isnan(to) || from > to) {
    throw InputError(data.source + ": segment [" + FormatNumber(from) + ", " + FormatNumber(to) +
                     "] (expected from <= to)");
  }
  std::vector<bool> keep(data.rows());
  bool any = false;
  for (size_t i = 0; i < data.rows(); ++i) {
    keep[i] = data.index[i] >= from && data.index[i] <= to;
    any = any || keep[i];
  }
  if (!any) {
    throw InputError(data.source + ": no row in the segment [" + FormatNumber(from) + ", " + FormatNumber(to) +
                     "] " + data.index_unit + " (the data run " + IndexRange(data) + ")");
  }
  return KeepRows(data, keep);
}

Dataset Detrend(const Dataset& data, const std::vector<std::string>& channels, DetrendMode mode) {
  data.Validate();
  Dataset out = data;
  for (const size_t k : Selected(data, channels)) {
    std::vector<double>& y = out.channels[k].values;
    // Centre the index before fitting so that a depth of thousands of metres does not cost the
    // slope its precision.
    double n = 0.0, t_mean = 0.0, y_mean = 0.0;
    for (size_t i = 0; i < y.size(); ++i) {
      if (std::isnan(y[i])) continue;
      n += 1.0;
      t_mean += data.index[i];
      y_mean += y[i];
    }
    const size_t needed = mode == DetrendMode::kMean ? 1 : 2;
    if (n < static_cast<double>(needed)) {
      throw InputError(data.source + ": channel '" + out.channels[k].name + "' has " +
                       std::to_string(static_cast<size_t>(n)) + " finite samples (expected at least " +
                       std::to_string(needed) + " to remove its " +
                       (mode == DetrendMode::kMean ? "mean" : "linear trend") + ")");
    }
    t_mean /= n;
    y_mean /= n;
    double slope = 0.0;
    if (mode == DetrendMode::kLinear) {
      double stt = 0.0, sty = 0.0;
      for (size_t i = 0; i < y.size(); ++i) {
        if (std::isnan(y[i])) continue;
        const double dt = data.index[i] - t_mean;
        stt += dt * dt;
        sty += dt * (y[i] - y_mean);
      }
      // A strictly increasing index with two samples has stt > 0.
      slope = sty / stt;
    }
    for (size_t i = 0; i < y.size(); ++i) y[i] -= y_mean + slope * (data.index[i] - t_mean);
  }
  return out;
}

Dataset Resample(const Dataset& data, double step) {
  data.Validate();
  if (!(step > 0.0) || !std::isfinite(step)) {
    throw InputError(data.source + ": resampling step " + FormatNumber(step) + " (expected a finite step > 0, in " +
                     data.index_unit + ")");
  }
  if (data.rows() == 0) throw InputError(data.source + ": no rows to resample");
  const double first = data.index.front();
  const double span = data.index.back() - first;
  const double cells = span / step;
  if (!(cells < kMaxGridRows)) {
    throw InputError(data.source + ": resampling " + IndexRange(data) + " with step " + FormatNumber(step) +
                     " would make " + FormatNumber(cells + 1) + " rows (more than 1e8; is the step in " +
                     data.index_unit + "?)");
  }
  const size_t m = static_cast<size_t>(std::floor(cells + 1e-9)) + 1;

  Dataset out = data;
  out.index.resize(m);
  for (Channel& c : out.channels) c.values.assign(m, kNaN);
  size_t i = 0;
  const size_t n = data.rows();
  for (size_t g = 0; g < m; ++g) {
    // Computed from g, not accumulated, so the grid does not drift; clamped because the last point
    // may lie up to 1e-9 step beyond the last row.
    const double t = std::min(first + static_cast<double>(g) * step, data.index.back());
    while (i + 1 < n && data.index[i + 1] <= t) ++i;
    if (data.index[i] == t) {
      for (size_t k = 0; k < data.channels.size(); ++k) out.channels[k].values[g] = data.channels[k].values[i];
    } else {
      const double w = (t - data.index[i]) / (data.index[i + 1] - data.index[i]);
      for (size_t k = 0; k < data.channels.size(); ++k) {
        const double y0 = data.channels[k].values[i], y1 = data.channels[k].values[i + 1];
        out.channels[k].values[g] = y0 + w * (y1 - y0);  // NaN if either is NaN
      }
    }
    out.index[g] = first + static_cast<double>(g) * step;
  }
  switch (data.index_kind) {
    case IndexKind::kTime:
      out.sample_time = step;
      break;
    case IndexKind::kDepth:
      out.sample_time = 0.0;
      break;
    case IndexKind::kSample:
      for (size_t g = 0; g < m; ++g) out.index[g] = static_cast<double>(g);
      out.sample_time = data.sample_time * step;
      break;
  }
  return out;
}

Dataset HandleNulls(const Dataset& data, NullPolicy policy, const std::vector<std::string>& channels) {
  data.Validate();
  const std::vector<size_t> selected = Selected(data, channels);
  switch (policy) {
    case NullPolicy::kFail:
      for (size_t i = 0; i < data.rows(); ++i) {
        for (const size_t k : selected) {
          if (std::isnan(data.channels[k].values[i])) {
            throw InputError(data.source + ": row " + std::to_string(i + 1) + " (" + data.index_name + " " +
                             FormatNumber(data.index[i]) + " " + data.index_unit + "): channel '" +
                             data.channels[k].name + "' is null (expected no missing samples)");
          }
        }
      }
      return data;
    case NullPolicy::kRemoveRows: {
      std::vector<bool> keep(data.rows(), true);
      bool removed = false, any = false;
      for (size_t i = 0; i < data.rows(); ++i) {
        for (const size_t k : selected) keep[i] = keep[i] && !std::isnan(data.channels[k].values[i]);
        removed = removed || !keep[i];
        any = any || keep[i];
      }
      if (!any) {
        throw InputError(data.source + ": every row has a null in at least one of the channels, so removing them "
                                       "leaves no data (expected some complete rows; nulls = \"interpolate\" fills them)");
      }
      // Rows removed only before the first and after the last complete row leave one run of rows
      // at the file's step; a gap inside it does not (a null in the first row was refused as "no
      // uniform time step").
      const auto first = std::find(keep.begin(), keep.end(), true);
      const auto last = std::find(keep.rbegin(), keep.rend(), true).base();
      const bool one_run = std::find(first, last, false) == last;
      Dataset out = KeepRows(data, keep);
      if (removed && !one_run) out.sample_time = 0.0;
      return out;
    }
    case NullPolicy::kInterpolate: {
      Dataset out = data;
      for (const size_t k : selected) {
        std::vector<double>& y = out.channels[k].values;
        size_t last = y.size();  // last finite sample so far; y.size() = none yet
        for (size_t i = 0; i < y.size(); ++i) {
          if (std::isnan(y[i])) continue;
          if (last == y.size()) {
            for (size_t j = 0; j < i; ++j) y[j] = y[i];  // hold the first sample backwards
          } else {
            const double t0 = data.index[last], t1 = data.index[i];
            for (size_t j = last + 1; j < i; ++j) y[j] = y[last] + (data.index[j] - t0) / (t1 - t0) * (y[i] - y[last]);
          }
          last = i;
        }
        if (last == y.size()) {
          throw InputError(data.source + ": channel '" + out.channels[k].name +
                           "' has no finite sample to interpolate from (every row is null)");
        }
        for (size_t j = last + 1; j < y.size(); ++j) y[j] = y[last];  // hold the last sample forwards
      }
      return out;
    }
  }
  return data;
}

MergedDataset Merge(const std::vector<Dataset>& experiments) {
  if (experiments.empty()) throw InputError("Merge: no datasets to merge (expected at least one)");
  const Dataset& head = experiments.front();
  std::string sources;
  for (size_t e = 0; e < experiments.size(); ++e) {
    const Dataset& d = experiments[e];
    d.Validate();
    if (d.rows() == 0) {
      throw InputError("Merge: experiment " + std::to_string(e + 1) + " (" + d.source +
                       ") has no rows (expected data in every experiment)");
    }
    sources += (e == 0 ? "" : ", ") + d.source;
    const std::string which = "Merge: experiment " + std::to_string(e + 1) + " (" + d.source + ")";
    if (d.index_kind != head.index_kind || d.index_unit != head.index_unit) {
      throw InputError(which + " is indexed by '" + d.index_name + "' in " + d.index_unit + ", experiment 1 by '" +
                       head.index_name + "' in " + head.index_unit + " (expected the same kind of index)");
    }
    if (d.channels.size() != head.channels.size()) {
      throw InputError(which + " has " + std::to_string(d.channels.size()) + " channels, experiment 1 has " +
                       std::to_string(head.channels.size()) + " (expected the same channels)");
    }
    for (const Channel& c : head.channels) {
      const int k = d.IndexOf(c.name);
      if (k < 0) throw InputError(which + " has no channel '" + c.name + "' (expected the channels of experiment 1)");
      if (d.channels[k].unit != c.unit) {
        throw InputError(which + ": channel '" + c.name + "' is in '" + d.channels[k].unit + "', in experiment 1 in '" +
                         c.unit + "' (expected the same units)");
      }
    }
  }

  MergedDataset out;
  Dataset& m = out.data;
  m.name = head.name;
  m.source = experiments.size() == 1 ? head.source : "merge of " + sources;
  m.generated = std::all_of(experiments.begin(), experiments.end(), [](const Dataset& e) { return e.generated; });
  m.index_kind = head.index_kind;
  m.index_name = head.index_name;
  m.index_unit = head.index_unit;
  for (const Channel& c : head.channels) m.channels.push_back(Channel{c.name, c.unit, c.source_unit, {}});

  bool common_ts = head.index_kind != IndexKind::kDepth && head.sample_time > 0.0;
  for (const Dataset& d : experiments) common_ts = common_ts && d.sample_time == head.sample_time;

  for (const Dataset& d : experiments) {
    out.experiment_starts.push_back(m.rows());
    double shift = 0.0;
    if (!common_ts && m.rows() > 0 && !(d.index.front() > m.index.back())) {
      // One mean step of the previous experiment after its end.
      const size_t prev_start = out.experiment_starts[out.experiment_starts.size() - 2];
      const size_t prev_rows = m.rows() - prev_start;
      const double gap =
          prev_rows > 1 ? (m.index.back() - m.index[prev_start]) / static_cast<double>(prev_rows - 1) : 1.0;
      shift = m.index.back() + gap - d.index.front();
    }
    for (size_t i = 0; i < d.rows(); ++i) {
      const double k = static_cast<double>(m.index.size());
      if (common_ts) {
        m.index.push_back(head.index_kind == IndexKind::kTime ? head.index.front() + k * head.sample_time : k);
      } else {
        m.index.push_back(d.index[i] + shift);
      }
    }
    for (Channel& c : m.channels) {
      const std::vector<double>& v = d.channels[d.IndexOf(c.name)].values;
      c.values.insert(c.values.end(), v.begin(), v.end());
    }
  }
  m.sample_time = common_ts ? head.sample_time : 0.0;
  m.Validate();
  return out;
}

}  // namespace derrick::io
