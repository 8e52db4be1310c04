#include "rop/fit_rop_job.h"
#include "rop/drilling_bounds.h"
#include "rop/shared_rop_fits.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <iostream>
#include <map>

#include "derrick/identification/rop_fit.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "job/experiment_spec.h"
#include "job/solver_spec.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/warning.h"

namespace derrick::app {
namespace {

namespace id = identification;

constexpr double kGallonPerMinute = 3.785411784e-3 / 60.0;  // m³/s
constexpr double kPoundPerGallon = 119.826427316897;        // kg/m³

// The textbook's jet impact force, Fj = 0.01823·Cd·q·√(ρ·Δp) lbf (q in gpm, ρ in lb/gal, Δp in psi),
// Cd = 0.95, with the pump pressure standing in for the bit's pressure drop (the log has no nozzle
// sizes): a proxy that moves with the hydraulics, which is what f8's exponent needs.
double JetForceProxy(double flow, double pump_pressure, double mud_weight) {
  const double q_gpm = flow / kGallonPerMinute, rho_ppg = mud_weight / kPoundPerGallon;
  const double dp_psi = pump_pressure / 6894.757293168;
  if (!(q_gpm > 0.0) || !(dp_psi > 0.0)) return NAN;
  return 0.01823 * 0.95 * q_gpm * std::sqrt(rho_ppg * dp_psi) * units::kPoundForce;
}

// A model's name as part of a file name: lower case, anything but letters and digits '_'.
std::string FileSlug(const std::string& name) {
  std::string slug;
  for (char c : name) slug += std::isalnum(static_cast<unsigned char>(c)) ? static_cast<char>(std::tolower(c)) : '_';
  return slug;
}

std::string Join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& x : v) out += (out.empty() ? "" : " ") + x;
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// One colour and marker per model in every figure (the log is blue): Bourgoyne-Young red filled
// dots, Bingham green open squares, Warren orange pluses. The scatters of the three lie on each
// other; open and thin markers let the ones drawn first show through.
void StyleModel(id::RopModelKind kind, PlotSeries& s) {
  switch (kind) {
    case id::RopModelKind::kBourgoyneYoung: s.colour = PlotColour::kRed, s.marker = PlotMarker::kDot; break;
    case id::RopModelKind::kBingham: s.colour = PlotColour::kGreen, s.marker = PlotMarker::kSquare; break;
    case id::RopModelKind::kWarren: s.colour = PlotColour::kOrange, s.marker = PlotMarker::kPlus; break;
  }
  s.marker_size = s.style != "points" ? 1.0 : s.marker == PlotMarker::kDot ? 0.5 : 0.8;
}

}  // namespace

FitRopSpec ReadFitRopSpec(const JobFile& job, const RunOptions& options) {
  const JobTable root = job.root();
  FitRopSpec s;
  s.name = ReadFileSafeName(root, "name");
  s.description = root.String("description", "");
  const JobTable data_t = root.Table("data");
  s.data = LoadDataset(data_t);
  // Each column in the quantity the models take; the log's index (a LAS DEPT, a WITSML depth
  // curve) is a column like any other.
  const auto column = [&](const char* key, const char* si, bool required) -> std::vector<double> {
    if (!required && !data_t.Has(key)) return {};
    return UseChannel(data_t, key, data_t.String(key), s.data, si, /*allow_index=*/true).values;
  };
  s.depth = column("depth", "m", true);
  s.wob = column("wob", "N", true);
  s.rotary_speed = column("rotary_speed", "rad/s", true);
  s.rop = column("rop", "m/s", true);
  s.flow = column("flow", "m3/s", false);
  s.pump_pressure = column("pump_pressure", "Pa", false);
  // A depth is measured down from the rig floor: a negated column was fitted as windows from
  // -1584 m, which optimize's from_fit then refused.
  for (size_t k = 0; k < s.depth.size(); ++k) {
    if (s.depth[k] < 0.0) {
      data_t.Fail("depth", s.data.source + ": the column '" + data_t.String("depth") + "' is " + FormatNumber(s.depth[k], 6) +
                               " m at data row " + std::to_string(k + 1) + ": expected depths >= 0 (measured down from the rig floor)");
    }
  }
  s.rule = {2.0 * units::kKiloPoundForce, 20.0 * units::kRpm, 2.0 * units::kFeetPerHour, 400.0 * units::kFeetPerHour,
            100.0 * kGallonPerMinute};
  if (const auto f = root.OptionalTable("filter")) {
    s.rule.min_wob = f->Quantity("min_wob", "N", s.rule.min_wob);
    s.rule.min_rotary_speed = f->Quantity("min_rotary_speed", "rad/s", s.rule.min_rotary_speed);
    s.rule.min_rop = f->Quantity("min_rop", "m/s", s.rule.min_rop);
    s.rule.max_rop = f->Quantity("max_rop", "m/s", s.rule.max_rop);
    s.rule.min_flow = f->Quantity("min_flow", "m3/s", s.rule.min_flow);
    // The flow filter acts only on a logged flow: without one it was dropped without a word (0,
    // which filters nothing, is the filter turned off).
    if (f->Has("min_flow") && s.rule.min_flow > 0.0 && s.flow.empty()) {
      f->Fail("min_flow", "filters on the mud flow, but [data] names no flow column: give data.flow = \"<column>\" or remove min_flow");
    }
    if (!(s.rule.max_rop > s.rule.min_rop)) f->Fail("max_rop", "must be above min_rop");
  }
  const JobTable fit_t = root.Table("fit");
  for (const std::string& m : fit_t.Has("models") ? fit_t.Strings("models") : std::vector<std::string>{"bourgoyne_young"}) {
    try {
      s.models.push_back(id::ParseRopModelKind(m));
    } catch (const InputError& e) {
      fit_t.Fail("models", e.what());
    }
    if (std::count(s.models.begin(), s.models.end(), s.models.back()) > 1) {
      fit_t.Fail("models", "'" + m + "' is given twice: each model is fitted once");
    }
  }
  if (s.models.empty()) fit_t.Fail("models", "name at least one model (bourgoyne_young, bingham, warren)");
  // A positive, finite length; 0, a negative or an infinite window would never advance the
  // window loop (the loop is also counted, but a window must mean something first).
  const auto length = [&](const char* key, double fallback) {
    const double v = fit_t.Quantity(key, "m", fallback);
    if (!(v > 0.0) || !std::isfinite(v)) fit_t.Fail(key, "must be a positive, finite length (e.g. \"1000 ft\")");
    return v;
  };
  s.window = length("window", 1000.0 * units::kFoot);
  s.holdout = fit_t.Number("holdout", 0.25);
  if (!(s.holdout > 0.0 && s.holdout < 0.9)) fit_t.Fail("holdout", "must be a fraction in (0, 0.9)");
  s.holdout_mode = fit_t.Choice("holdout_mode", {"deepest", "blocks"}, "deepest");
  s.block_length = length("block_length", 50.0 * units::kFoot);
  // The blocks are the "blocks" mode's: in the default "deepest" mode the key was read and ignored.
  if (fit_t.Has("block_length") && s.holdout_mode != "blocks") {
    fit_t.Fail("block_length", "is the holdout blocks' length: it needs holdout_mode = \"blocks\" (the holdout is now the deepest part of each window)");
  }
  s.min_samples = fit_t.Int("min_samples", 50);
  if (s.min_samples < 10) fit_t.Fail("min_samples", "must be >= 10");
  s.min_samples_where = fit_t.Where("min_samples");
  s.block_length_where = fit_t.Where("block_length");
  s.fit.loss = fit_t.Choice("loss", {"huber", "cauchy", "none"}, "cauchy");
  s.fit.loss_scale = fit_t.Positive("loss_scale", s.fit.loss_scale);
  s.fit.bit_diameter = fit_t.Quantity("bit_diameter", "m", s.fit.bit_diameter);
  if (const auto bad = BitDiameterProblem(s.fit.bit_diameter)) fit_t.Fail("bit_diameter", *bad);
  s.mud_weight = fit_t.Quantity("mud_weight", "kg/m3", 9.0 * kPoundPerGallon);
  // Drilling muds weigh 7 to 20 ppg (840 to 2400 kg/m3); 1e9 ppg ran.
  if (!(s.mud_weight >= 500.0 && s.mud_weight <= 3000.0)) {
    fit_t.Fail("mud_weight", "expected a drilling fluid's density, 500 ... 3000 kg/m3 (4.2 ... 25 ppg; e.g. \"9 ppg\"), got " +
                                 FormatNumber(s.mud_weight, 6) + " kg/m3");
  }
  // It enters only the jet-impact term, which needs the flow and the pump pressure: without them
  // the value was read and ignored.
  if (fit_t.Has("mud_weight") && (s.flow.empty() || s.pump_pressure.empty())) {
    fit_t.Fail("mud_weight", "enters only the jet-impact term, which needs the flow and pump_pressure columns ([data] maps " +
                                 std::string(s.flow.empty() && s.pump_pressure.empty() ? "neither" : s.flow.empty() ? "no flow" : "no pump_pressure") +
                                 "): remove it, or map both");
  }

  // The windows the log can fill. The windows tile the depth span of the log, so a window below
  // the log's mean depth spacing (span / rows) means more windows than rows, nearly all empty,
  // and a tiny one (1e-20 m) a count that the loop would take forever over.
  double shallowest = INFINITY, deepest = -INFINITY;
  for (const double d : s.depth) {
    if (std::isfinite(d)) shallowest = std::min(shallowest, d), deepest = std::max(deepest, d);
  }
  const double span = deepest > shallowest ? deepest - shallowest : 0.0;
  s.depth_span = span;
  const double rows = static_cast<double>(s.data.rows());
  if (!(span / s.window <= rows)) {
    fit_t.Fail("window", "is " + FormatNumber(s.window / units::kFoot, 4) + " ft, smaller than the log's mean depth spacing (" +
                             FormatNumber(span / rows / units::kFoot, 4) + " ft: " + FormatNumber(span / units::kFoot, 6) +
                             " ft of depth in " + std::to_string(s.data.rows()) + " rows of " + s.data.source +
                             "): it would make " + FormatNumber(span / s.window, 3) +
                             " windows, more than the log has rows; expected a window that holds min_samples = " +
                             std::to_string(s.min_samples) + " rows, about " +
                             FormatNumber(s.min_samples * span / rows / units::kFoot, 4) + " ft or more");
  }
  if (s.holdout_mode == "blocks") {
    const int every = std::max(2, static_cast<int>(std::lround(1.0 / s.holdout)));
    if (!(s.window / s.block_length >= every)) {
      fit_t.Fail("block_length", "is " + FormatNumber(s.block_length / units::kFoot, 4) + " ft: a " +
                                     FormatNumber(s.window / units::kFoot, 4) + "-ft window holds " +
                                     FormatNumber(s.window / s.block_length, 3) + " blocks and holdout = " +
                                     FormatNumber(s.holdout, 3) + " holds out every " + std::to_string(every) +
                                     "th, so no block would be held out; expected block_length <= window / " +
                                     std::to_string(every));
    }
    if (!(s.window / s.block_length <= rows)) {
      fit_t.Fail("block_length", "is " + FormatNumber(s.block_length / units::kFoot, 4) +
                                     " ft: more blocks per window than the log has rows; expected a block that "
                                     "holds rows of the log");
    }
  }
  solvers::LeastSquaresOptions solver;
  ReadSolverOptions(root, &solver);
  s.fit.method = solver.method;
  s.fit.optimality_tolerance = solver.optimality_tolerance;
  // [fit.bounds.<model>] name = [lower, upper]: replaces the literature defaults per coefficient.
  if (const auto bt = fit_t.OptionalTable("bounds")) {
    for (const std::string& model_name : bt->Keys()) {
      id::RopModelKind kind;
      try {
        kind = id::ParseRopModelKind(model_name);
      } catch (const InputError& e) {
        bt->Fail(model_name, e.what());
      }
      const JobTable mt = bt->Table(model_name);
      const id::RopCoefficientBounds d = id::DefaultBounds(kind);
      std::vector<double> lo = d.lower, hi = d.upper;
      for (const std::string& c : mt.Keys()) {
        const auto it = std::find(d.names.begin(), d.names.end(), c);
        if (it == d.names.end()) mt.Fail(c, "not a coefficient of " + model_name);
        const std::vector<double> v = mt.Numbers(c);
        if (v.size() != 2 || !(v[0] < v[1])) mt.Fail(c, "must be [lower, upper] with lower < upper");
        // The WOB and rotary-speed exponents: below 0 the ROP grows without bound as the WOB falls
        // to the threshold or the speed to 0, and `derrick optimize` has no optimum to find.
        if ((c == "a5" || c == "a6") && v[0] < 0.0) {
          mt.Fail(c, "lower = " + FormatNumber(v[0], 6) + ": the " + (c == "a5" ? "WOB" : "rotary-speed") +
                         " exponent must stay >= 0 (a negative one makes the ROP grow without bound as the " +
                         (c == "a5" ? "WOB falls to the threshold" : "speed falls to 0") + ")");
        }
        lo[static_cast<size_t>(it - d.names.begin())] = v[0];
        hi[static_cast<size_t>(it - d.names.begin())] = v[1];
      }
      s.bounds[kind] = {lo, hi};
    }
  }
  s.limits = ReadResourceLimits(job.root(), options);
  job.CheckAllKeysUsed();
  // The log is read already (its file bounds it); what the fits add is one Jacobian per window, of
  // at most all rows by the largest model's coefficients (Bourgoyne-Young: 8), per model at a time.
  s.estimate.Add("the log", static_cast<double>(s.data.rows()) * (s.data.channels.size() + 1) * 8.0);
  s.estimate.Add("a fit's Jacobian", static_cast<double>(s.data.rows()) * 8.0 * 8.0);
  CheckResources(s.estimate, s.limits, job.path().string());
  return s;
}

int RunFitRopJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  FitRopSpec s = ReadFitRopSpec(job, options);
  // A window longer than the log is one window over all of it: allowed (the default 1000 ft on a
  // short log), but said, since the fit then reports no change of the coefficients with depth.
  if (s.depth_span > 0.0 && s.window > s.depth_span) {
    PrintWarning("fit-rop", "the window (" + FormatNumber(s.window / units::kFoot, 6) + " ft) is longer than the log's depth span (" +
                                FormatNumber(s.depth_span / units::kFoot, 6) + " ft): one window over the whole log, no coefficients against depth");
  }
  const std::string& name = s.name;
  const std::string& description = s.description;
  const io::Dataset& data = s.data;
  const OffBottomRule& rule = s.rule;
  const std::vector<double>* depth = &s.depth;
  const std::vector<double>* wob = &s.wob;
  const std::vector<double>* rpm = &s.rotary_speed;
  const std::vector<double>* rop = &s.rop;
  const std::vector<double>* flow = s.flow.empty() ? nullptr : &s.flow;
  const std::vector<double>* pump = s.pump_pressure.empty() ? nullptr : &s.pump_pressure;
  auto& bounds = s.bounds;

  // The off-bottom rule, row by row; the counts say what it removed and why.
  std::map<std::string, int> removed;
  std::vector<id::RopSample> samples;
  for (size_t k = 0; k < data.rows(); ++k) {
    const double w = (*wob)[k], n = (*rpm)[k], r = (*rop)[k], d = (*depth)[k];
    const double q = flow ? (*flow)[k] : NAN;
    std::string why;
    if (!std::isfinite(w) || !std::isfinite(n) || !std::isfinite(r) || !std::isfinite(d)) {
      why = "null value";
    } else if (w < rule.min_wob) {
      why = "WOB below min_wob";
    } else if (n < rule.min_rotary_speed) {
      why = "rotary speed below min_rotary_speed";
    } else if (r < rule.min_rop || r > rule.max_rop) {
      why = "ROP outside [min_rop, max_rop]";
    } else if (flow && !(q >= rule.min_flow)) {
      why = "flow below min_flow";
    } else if (!(w / units::kKiloPoundForce / (s.fit.bit_diameter / units::kInch) > s.fit.normals.threshold_klb_in)) {
      why = "WOB per diameter below the threshold";
    }
    if (!why.empty()) {
      ++removed[why];
      continue;
    }
    id::RopSample x;
    x.depth = d, x.wob = w, x.rotary_speed = n, x.rop = r;
    if (flow && pump) x.jet_force = JetForceProxy(q, (*pump)[k], s.mud_weight);
    if (flow && pump && !std::isfinite(x.jet_force)) {
      ++removed["no jet-force proxy (flow or pump pressure not positive)"];
      continue;
    }
    samples.push_back(x);
  }
  if (static_cast<int>(samples.size()) < s.min_samples) {
    // Why the rows went: a column of nulls (a pump pressure never logged) reads differently from a
    // filter set too tight.
    std::string reasons, most;
    int most_removed = 0;
    for (const auto& [why, count] : removed) {
      reasons += (reasons.empty() ? "" : ", ") + why + ": " + std::to_string(count);
      if (count > most_removed) most = why, most_removed = count;
    }
    // Blamed on the [filter] key that removed the most rows where the job sets it (a min_wob above
    // every row's WOB was blamed on [fit.min_samples]).
    std::string where = s.min_samples_where;
    if (const auto filter = job.root().OptionalTable("filter")) {
      for (const char* key : {"min_wob", "min_rotary_speed", "min_rop", "max_rop", "min_flow"}) {
        if (filter->Has(key) && most.find(key) != std::string::npos) {
          where = filter->Where(key);
          break;
        }
      }
    }
    throw InputError(where + " " + data.source + ": " + std::to_string(samples.size()) + " of its " +
                     std::to_string(data.rows()) + " rows pass the off-bottom filter ([filter]), fewer than min_samples = " +
                     std::to_string(s.min_samples) + (reasons.empty() ? "" : " (removed: " + reasons + ")"));
  }
  // A ROP that never changes (a constant or placeholder column) leaves nothing to explain: every
  // window's R^2 divided round-off by round-off (-1e28, reported "converged").
  {
    const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end(),
                                              [](const id::RopSample& a, const id::RopSample& b) { return a.rop < b.rop; });
    if (!(hi->rop - lo->rop > 1e-9 * hi->rop)) {
      throw InputError(job.root().Table("data").Where("rop") + " " + data.source + ": the ROP is " +
                       FormatNumber(hi->rop / units::kFeetPerHour, 6) + " ft/h in every one of the " +
                       std::to_string(samples.size()) +
                       " rows that pass the filter: a model of how the ROP depends on WOB and rotary speed needs a ROP "
                       "that varies (a constant column is a placeholder, not a log)");
    }
  }
  std::sort(samples.begin(), samples.end(), [](const id::RopSample& a, const id::RopSample& b) { return a.depth < b.depth; });

  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  nlohmann::json windows = nlohmann::json::array(), optimizer_windows = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  std::vector<double> csv_from, csv_to, csv_model, csv_r2, csv_r2_log, csv_rmse, csv_train, csv_test;
  // Plot data: measured ROP and each model's prediction against depth; BY log residuals. ROP on a
  // log axis: one window's extrapolating fit can predict several times the log's rates, which on a
  // linear axis squashes the bulk of the well into the bottom tenth.
  PlotSpec rop_plot{"ROP against depth: the log and each window's fits (log scale)", "depth [ft]", "ROP [ft/h]", "", {}};
  rop_plot.log_y = true;
  PlotSpec residual_plot{"Log residuals ln(ROP / ROP_model) of each window's fit, training and hold-out rows",
                         "depth [ft]", "ln residual", "", {}};
  PlotSpec r2_plot{"Hold-out R^2 (ROP, linear) of each window", "window centre depth [ft]", "R^2", "", {}};
  {
    PlotSeries measured{"log (filtered)", {}, {}, "points"};  // points: a 1-px dot is invisible in the legend
    for (const id::RopSample& x : samples) {
      measured.x.push_back(x.depth / units::kFoot);
      measured.y.push_back(x.rop / units::kFeetPerHour);
    }
    rop_plot.series.push_back(measured);
  }
  std::map<id::RopModelKind, PlotSeries> prediction_series, residual_series, holdout_residual_series, r2_series;
  struct Tally {
    int fits = 0, converged = 0, failed = 0;
    std::vector<double> holdout_r2;
  };
  std::map<id::RopModelKind, Tally> tally;  // the headline printed at the end
  double total_fit_s = 0.0;
  const double first = samples.front().depth, last = samples.back().depth;
  // Counted, not accumulated: ReadFitRopSpec bounds the count by the log's rows, and `from` is
  // first + i·window, so a window small against the depth cannot stall the loop.
  const size_t window_count = static_cast<size_t>(std::floor((last - first) / s.window)) + 1;
  ProgressPrinter progress("fit-rop " + s.name, ProgressOptions{options.quiet});
  // Each window's training and hold-out rows first, then every (window, model) fit at once (they
  // are independent: on the job's threads, and under mpirun on every rank), then the outputs.
  struct WindowRows {
    double from = 0.0, to = 0.0;
    std::vector<id::RopSample> all, train, test;
  };
  std::vector<WindowRows> usable;
  size_t lost_to_blocks = 0;  // windows with their min_samples rows whose held-out blocks held fewer than 2
  for (size_t i = 0; i < window_count; ++i) {
    WindowRows wr;
    wr.from = first + static_cast<double>(i) * s.window;
    wr.to = wr.from + s.window;
    for (const id::RopSample& x : samples) {
      if (x.depth >= wr.from && x.depth < wr.to) wr.all.push_back(x);
    }
    const std::vector<id::RopSample>& w = wr.all;
    if (static_cast<int>(w.size()) < s.min_samples) continue;
    // Hold-out: the deepest fraction (extrapolation downwards, the harder test), or every k-th
    // block (interpolation between neighbouring rock).
    if (s.holdout_mode == "deepest") {
      const size_t split = static_cast<size_t>(std::floor((1.0 - s.holdout) * w.size()));
      wr.train.assign(w.begin(), w.begin() + split);
      wr.test.assign(w.begin() + split, w.end());
    } else {
      const int every = std::max(2, static_cast<int>(std::lround(1.0 / s.holdout)));
      for (const id::RopSample& x : w) {
        const int block = static_cast<int>(std::floor((x.depth - wr.from) / s.block_length));
        (block % every == every - 1 ? wr.test : wr.train).push_back(x);
      }
    }
    if (static_cast<int>(wr.train.size()) < s.min_samples / 2 || wr.test.size() < 2) {
      lost_to_blocks += s.holdout_mode == "blocks";
      continue;
    }
    usable.push_back(std::move(wr));
  }
  std::vector<RopFitTask> tasks;
  for (const WindowRows& wr : usable) {
    for (id::RopModelKind kind : s.models) {
      RopFitTask t{kind, &wr.train, s.fit};
      if (bounds.count(kind)) t.options.lower = bounds[kind].first, t.options.upper = bounds[kind].second;
      tasks.push_back(std::move(t));
    }
  }
  const long task_count = static_cast<long>(tasks.size());
  const std::vector<SharedRopFit> shared_fits = FitRopTasks(tasks, options.threads, [&](int done) {
    progress.Fraction(done, task_count, "fit " + std::to_string(done) + "/" + std::to_string(task_count) + " (depth windows x models)");
  });
  for (size_t k = 0; k < usable.size(); ++k) {
    const double from = usable[k].from, to = usable[k].to;
    const std::vector<id::RopSample>& w = usable[k].all;
    const std::vector<id::RopSample>& train = usable[k].train;
    const std::vector<id::RopSample>& test = usable[k].test;
    nlohmann::json wj = {{"from_m", from}, {"to_m", to}, {"from_ft", from / units::kFoot}, {"to_ft", to / units::kFoot},
                         {"train_samples", train.size()}, {"holdout_samples", test.size()},
                         {"holdout", s.holdout_mode}};
    nlohmann::json fits = nlohmann::json::array();
    nlohmann::json opt_window;
    for (size_t m = 0; m < s.models.size(); ++m) {
      const id::RopModelKind kind = s.models[m];
      const SharedRopFit& shared = shared_fits[k * s.models.size() + m];
      const id::RopFitResult& fit = shared.fit;
      total_fit_s += shared.seconds;
      const id::RopScore hold = id::ScoreRop(fit.model, test), seen = id::ScoreRop(fit.model, train);
      nlohmann::json coeffs = nlohmann::json::object();
      for (size_t i = 0; i < fit.model.names.size(); ++i) {
        coeffs[fit.model.names[i]] = {{"value", fit.model.coefficients[i]}, {"estimated", bool(fit.model.estimated[i])}};
      }
      fits.push_back({{"model", id::ToString(kind)},
                      {"coefficients", coeffs},
                      {"held", fit.reduction},
                      {"at_bound", fit.at_bound},
                      {"iterations", fit.iterations},
                      {"reweightings", fit.reweightings},
                      {"status", solvers::ToString(fit.status)},
                      {"optimality_relative_per_box_width", fit.optimality},
                      {"robust_cost_half_sum_rho", fit.final_cost},
                      {"termination", fit.termination},
                      {"holdout", {{"r2", hold.r2}, {"r2_log", hold.r2_log}, {"rmse_ft_per_h", hold.rmse / units::kFeetPerHour}}},
                      {"training", {{"r2", seen.r2}, {"r2_log", seen.r2_log}, {"rmse_ft_per_h", seen.rmse / units::kFeetPerHour}}}});
      rows.push_back({FormatNumber(from / units::kFoot, 5) + "-" + FormatNumber(to / units::kFoot, 5), id::ToString(kind),
                      std::to_string(train.size()) + "/" + std::to_string(test.size()), FormatNumber(seen.r2, 3),
                      FormatNumber(hold.r2, 3), FormatNumber(hold.r2_log, 3), FormatNumber(hold.rmse / units::kFeetPerHour, 4),
                      fit.at_bound.empty() ? "-" : Join(fit.at_bound), solvers::ToString(fit.status)});
      Tally& t = tally[kind];
      ++t.fits;
      t.converged += fit.status == solvers::SolverStatus::kConverged;
      t.failed += fit.status == solvers::SolverStatus::kFailed;
      t.holdout_r2.push_back(hold.r2);
      csv_from.push_back(from), csv_to.push_back(to), csv_model.push_back(static_cast<double>(kind));
      csv_r2.push_back(hold.r2), csv_r2_log.push_back(hold.r2_log), csv_rmse.push_back(hold.rmse);
      csv_train.push_back(train.size()), csv_test.push_back(test.size());
      PlotSeries& ps = prediction_series[kind];
      ps.label = id::ToString(kind);
      ps.style = "points";
      StyleModel(kind, ps);
      PlotSeries& rs = residual_series[kind];
      rs.label = id::ToString(kind);
      rs.style = "points";
      StyleModel(kind, rs);
      for (const id::RopSample& x : w) {
        const double p = id::PredictRop(fit.model, x);
        ps.x.push_back(x.depth / units::kFoot);
        ps.y.push_back(p / units::kFeetPerHour);
      }
      // The residuals of the rows the fit saw and of those it did not, apart: the title promised
      // both, and one colour could not tell them apart.
      PlotSeries& hs = holdout_residual_series[kind];
      hs.label = id::ToString(kind) + ", hold-out rows";
      hs.style = "points";
      hs.colour = PlotColour::kBlack;
      hs.marker = PlotMarker::kCircle;
      hs.marker_size = 0.8;
      rs.label = id::ToString(kind) + ", training rows";
      for (const auto& [rows, series] : {std::pair{&train, &rs}, std::pair{&test, &hs}}) {
        for (const id::RopSample& x : *rows) {
          series->x.push_back(x.depth / units::kFoot);
          series->y.push_back(std::log(x.rop / id::PredictRop(fit.model, x)));
        }
      }
      PlotSeries& r2s = r2_series[kind];
      r2s.label = id::ToString(kind);
      r2s.style = "linespoints";
      StyleModel(kind, r2s);
      r2s.x.push_back(0.5 * (from + to) / units::kFoot);
      r2s.y.push_back(hold.r2);
      if (kind == id::RopModelKind::kBourgoyneYoung) {
        // What `derrick optimize` needs: the window's model and the logged operating point.
        std::vector<double> ws, ns, rs2, fs, ds;
        for (const id::RopSample& x : w) {
          ws.push_back(x.wob), ns.push_back(x.rotary_speed), rs2.push_back(x.rop), ds.push_back(x.depth);
          if (std::isfinite(x.jet_force)) fs.push_back(x.jet_force);
        }
        opt_window = {{"from_m", from},
                      {"to_m", to},
                      {"coefficients", fit.model.coefficients},
                      {"holdout_r2", hold.r2},
                      {"depth_m", Median(ds)},
                      {"logged_median", {{"wob_n", Median(ws)}, {"rotary_speed_rad_per_s", Median(ns)}, {"rop_m_per_s", Median(rs2)},
                                         {"jet_force_n", fs.empty() ? nlohmann::json() : nlohmann::json(Median(fs))}}}};
      }
    }
    wj["fits"] = fits;
    windows.push_back(wj);
    if (!opt_window.is_null()) optimizer_windows.push_back(opt_window);
  }
  if (windows.empty() && lost_to_blocks > 0) {
    // The windows held their rows, but the blocks split them so that the held-out ones held none
    // (blocks of half the log's depth step fall between its rows): blamed on min_samples before.
    throw InputError(s.block_length_where + " is " + FormatNumber(s.block_length / units::kFoot, 4) + " ft: in each of the " +
                     std::to_string(lost_to_blocks) + " windows with min_samples = " + std::to_string(s.min_samples) +
                     " rows of " + data.source + " the held-out blocks hold fewer than 2 rows (or the others fewer than "
                     "min_samples / 2); expected blocks of several of the log's depth steps");
  }
  if (windows.empty()) {
    throw InputError(s.min_samples_where + " " + data.source + ": no depth window has min_samples = " +
                     std::to_string(s.min_samples) + " filtered rows; lower min_samples or widen the window");
  }
  // The view from what a figure draws, with a margin: on a log axis autoscale ran to whole decades
  // (0.1 ... 1e4 ft/h for ROPs of 2 ... 400); from the log alone, an extrapolating window's
  // predictions above it were cut off.
  const auto view = [](PlotSpec& ps) {
    double lo = INFINITY, hi = 0.0;
    for (const PlotSeries& series : ps.series) {
      for (double r : series.y) {
        if (r > 0.0 && std::isfinite(r)) lo = std::min(lo, r), hi = std::max(hi, r);
      }
    }
    if (hi > lo) ps.y_range = std::pair{lo / 1.5, hi * 1.5};
  };
  const PlotSpec log_only = rop_plot;
  for (auto& [kind, ps] : prediction_series) rop_plot.series.push_back(ps);
  view(rop_plot);
  for (auto& [kind, r2s] : r2_series) r2_plot.series.push_back(r2s);
  std::vector<PlotFiles> plots;
  for (auto [file, ps] : {std::pair{"rop_vs_depth", rop_plot}, std::pair{"holdout_r2", r2_plot}}) {
    plots.push_back(dir.Plot(ps, file));
  }
  // With more than one model their clouds cover each other (Bourgoyne-Young's under Bingham's and
  // Warren's): each model also against the log alone.
  if (prediction_series.size() > 1) {
    for (auto& [kind, ps] : prediction_series) {
      PlotSpec one = log_only;
      one.title = "ROP against depth: the log and each window's " + ps.label + " fit (log scale)";
      one.series.push_back(ps);
      view(one);
      plots.push_back(dir.Plot(one, "rop_vs_depth_" + FileSlug(ps.label)));
    }
  }
  // The residuals one figure per model (small multiples): in one frame the three clouds cover each
  // other. Same axes' meaning, each model's own colour and marker.
  for (auto& [kind, rs] : residual_series) {
    PlotSpec one = residual_plot;
    const std::string model = id::ToString(kind);
    one.title += ": " + model;
    one.series = {rs, holdout_residual_series[kind]};
    plots.push_back(dir.Plot(one, "residuals_" + FileSlug(model)));
  }
  WriteCsv(dir.PathFor("fits.csv"), {{"window_from", "m", csv_from},
                                     {"window_to", "m", csv_to},
                                     {"model_0_by_1_bingham_2_warren", "1", csv_model},
                                     {"holdout_r2", "1", csv_r2},
                                     {"holdout_r2_log", "1", csv_r2_log},
                                     {"holdout_rmse", "m/s", csv_rmse},
                                     {"training_samples", "1", csv_train},
                                     {"holdout_samples", "1", csv_test}});
  WriteJson({{"derrick_rop_models", optimizer_windows},
             {"bit_diameter_m", s.fit.bit_diameter},
             {"normals", {{"normal_depth_ft", s.fit.normals.normal_depth_ft},
                          {"threshold_klb_in", s.fit.normals.threshold_klb_in}}},
             {"job_name", name}},
            dir.PathFor("rop_models.json"));
  nlohmann::json filter = {{"rows", data.rows()}, {"kept", samples.size()}, {"removed", removed},
                           {"rule", {{"min_wob_n", rule.min_wob}, {"min_rotary_speed_rad_per_s", rule.min_rotary_speed},
                                     {"min_rop_m_per_s", rule.min_rop}, {"max_rop_m_per_s", rule.max_rop},
                                     {"min_flow_m3_per_s", flow ? nlohmann::json(rule.min_flow) : nlohmann::json()}}}};
  nlohmann::json summary = NewJobSummary(name, "fit-rop", job);
  summary["resources"] = ResourceJson(s.estimate, s.limits);
  summary["description"] = description;
  summary["filter"] = filter;
  summary["windows"] = windows;
  summary["fit_time_s"] = total_fit_s;
  summary["plots"] = dir.plot_files();
  ReportBuilder report;
  report.Heading(1, "fit-rop: " + name);
  if (!description.empty()) report.Paragraph(description);
  std::string removed_text;
  for (const auto& [why, count] : removed) removed_text += (removed_text.empty() ? "" : ", ") + std::to_string(count) + " " + why;
  report.Paragraph("Off-bottom filter: " + std::to_string(samples.size()) + " of " + std::to_string(data.rows()) +
                   " rows kept (" + removed_text + ").");
  report.Heading(2, "Fits by depth window (hold-out: " +
                       (s.holdout_mode == "deepest" ? "the deepest " + FormatNumber(100 * s.holdout, 3) + " % of each"
                                                    : "every " + std::to_string(std::max(2, static_cast<int>(std::lround(1.0 / s.holdout)))) +
                                                          "th block of " + FormatNumber(s.block_length / units::kFoot, 3) + " ft") +
                       ")")
      .Table({"window [ft]", "model", "train/hold-out", "R^2 train", "R^2 hold-out", "R^2 hold-out (ln)",
              "RMSE hold-out [ft/h]", "at bound", "solver"},
             rows);
  for (const PlotFiles& p : plots) report.Image(p.image(), p);
  AddClusterTraffic(summary);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick fit-rop: " << name << " -> " << dir.final_dir().string() << "\n";
    for (auto& [kind, t] : tally) {
      std::sort(t.holdout_r2.begin(), t.holdout_r2.end());
      std::cout << "  " << id::ToString(kind) << ": " << t.fits << " window(s), " << t.converged
                << " converged, hold-out R^2 median " << FormatNumber(t.holdout_r2[t.holdout_r2.size() / 2], 3)
                << " (worst " << FormatNumber(t.holdout_r2.front(), 3) << ", best "
                << FormatNumber(t.holdout_r2.back(), 3) << ")\n";
    }
  }
  if (summary_out) *summary_out = summary;
  // Never silent, --quiet or not (docs/errors.md): a fit that failed gave no model (exit 1); one that
  // stalled or ran out of iterations gave a model with that status (exit 0, said here).
  long fits = 0, converged = 0, failed = 0;
  for (const auto& [kind, t] : tally) fits += t.fits, converged += t.converged, failed += t.failed;
  if (converged + failed < fits) {
    PrintWarning("fit-rop", std::to_string(fits - converged - failed) + " of " + std::to_string(fits) +
                                " fits ended before their optimality test held (their status is in report.md and summary.json)");
  }
  if (failed > 0) {
    if (!options.sweep_case) std::cerr << "derrick fit-rop: " << name << ": " << failed << " of " << fits << " fits failed; see "
              << (dir.final_dir() / "report.md").string() << "\n";
    return kExitJobFailed;
  }
  return kExitOk;
}

std::string FitRopHelp() {
  return "Job file keys of `derrick fit-rop JOB.toml`:\n"
         "  name, description\n"
         "[data] file = \"log.csv\" (relative to the job file; csv, las, witsml, mat), units = {column = \"unit\"}\n"
         "  (a column's unit, replacing the file's: needed for a column whose unit derrick does not know),\n"
         "  depth, wob, rotary_speed, rop (column names; the log's index too, e.g. depth = \"DEPT\" in a LAS file),\n"
         "  flow and pump_pressure (optional: f8's jet-force proxy)\n"
         "[filter] min_wob = \"2 klb\", min_rotary_speed = \"20 rpm\", min_rop = \"2 ft/h\", max_rop = \"400 ft/h\",\n"
         "  min_flow = \"100 gpm\" (rows failing any are off bottom, connections or spikes, and are not fitted)\n"
         "[fit] models = [\"bourgoyne_young\", \"bingham\", \"warren\"], window = \"1000 ft\", holdout = 0.25,\n"
         "  holdout_mode = \"deepest\" (that fraction at the bottom of each window) | \"blocks\" (every 1/holdout-th block of\n"
         "  block_length = \"50 ft\"), min_samples = 50, loss = \"cauchy\" | \"huber\" | \"none\", loss_scale = 0.3 (ln ROP),\n"
         "  bit_diameter = \"8.75 in\", mud_weight = \"9 ppg\" (window, block_length, bit_diameter and mud_weight > 0;\n"
         "  a window must not be below the log's mean depth spacing, and in blocks mode hold 1/holdout blocks)\n" +
         SolverHelp();
}

}  // namespace derrick::app
