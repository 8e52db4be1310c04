#include "simulate/simulate_figures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>

#include "derrick/loop/envelope_check.h"
#include "derrick/supervisor/travel_stations.h"
#include "derrick/units/units.h"
#include "support/number_format.h"

namespace derrick::app {
using loop::CaseResult;

namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() > suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// What another signal follows (a reference, a command), drawn dashed so that it stays visible on
// top of the signal that lies on it. The static friction Tsb too: it is the limit the applied
// torque must pass, and while the bit sticks the dynamic friction equals it and would cover it.
bool DrawnDashed(const std::string& signal) {
  return signal.find("reference") != std::string::npos || EndsWith(signal, "_command") || signal == "static_friction";
}

// The unit signal `signal` is shown in: the request's, else the one it is logged in.
std::string DisplayUnit(const sim::SignalLog& log, const std::string& signal, const std::string& unit) {
  return unit.empty() ? log.unit(log.Find(signal)) : unit;
}

// Series of one logged signal in a display unit ("" = as logged).
PlotSeries SeriesOf(const sim::SignalLog& log, const std::string& signal, const std::string& unit,
                    const std::string& label) {
  const std::vector<double>& y = log.Column(signal);
  PlotSeries ps;
  ps.label = label;
  ps.x = log.time();
  ps.y.reserve(y.size());
  const std::string& si = log.unit(log.Find(signal));
  if (!unit.empty()) units::CheckSameDimension(unit, si, "plot of '" + signal + "'");
  for (double v : y) ps.y.push_back(unit.empty() ? v : units::FromSi(v, unit));
  ps.dashed = DrawnDashed(signal);
  return ps;
}

// reference − measured in a panel under the response it explains (kLower): at the scale of the
// response a reference and its signal cover each other.
void AddTrackingError(const sim::SignalLog& log, const std::string& reference, const std::string& measured,
                      const std::string& unit, const std::string& unit_label, PlotSpec& ps) {
  PlotSeries error = SeriesOf(log, reference, unit, "error " + reference + " - " + measured);
  const PlotSeries y = SeriesOf(log, measured, unit, "");
  for (size_t k = 0; k < error.y.size(); ++k) error.y[k] -= y.y[k];
  error.axis = PlotAxis::kLower;
  error.dashed = false;
  ps.lower_label = "error [" + unit_label + "]";
  ps.series.insert(ps.series.begin(), std::move(error));
}

// The reference a logged speed follows: the drawworks loop's for the hook speed, the top drive's
// for the top-drive speed (its channel is rotary_speed_reference), else <signal>_reference.
std::string ReferenceOf(const std::string& signal) {
  if (signal == "top_drive_speed") return "rotary_speed_reference";
  return signal + "_reference";
}

// The signals that follow `leader`, the first plotted of which its error is taken against: a
// speed its reference, an actuator's torque its command (the hoist plant calls the drawworks
// torque motor_torque, the drilling plant drawworks_torque). Not the TPC target
// (position_reference): the hook approaches it at a limited speed, and the distance to go is
// read off the figure itself.
std::vector<std::string> FollowersOf(const std::string& leader) {
  if (leader == "rotary_speed_reference") return {"top_drive_speed"};
  if (leader == "position_reference") return {};
  if (leader == "drawworks_command") return {"motor_torque", "drawworks_torque"};
  if (leader == "top_drive_command") return {"top_drive_torque"};
  const std::string suffix = "_reference";
  if (!EndsWith(leader, suffix)) return {};
  return {leader.substr(0, leader.size() - suffix.size())};
}

// A level a signal is held to or stopped at, in SI.
struct Level {
  std::string label;
  double value;
  PlotColour colour = PlotColour::kAuto;
};

// The levels the [supervisor] holds `signal` to in this run: the WOB limiter's limit and the
// autonomous WOB modes' set-point (8.1, 8.2), the travel stations near the hook's travel.
std::vector<Level> SupervisorLevels(const supervisor::SupervisionConfig& s, const std::string& signal,
                                    const sim::SignalLog& log) {
  std::vector<Level> levels;
  if (!s.enabled) return levels;
  if (signal == "wob") {
    if (s.wob_limiter != "none") levels.push_back({"WOB limit (" + s.wob_limiter + " limiter)", s.wob_max});
    if (s.autonomous == "wob1" || s.autonomous == "wob2") levels.push_back({"WOB set-point", s.wob_setpoint});
  }
  if (signal == "hook_position" && s.stations != "none" && log.rows() > 0) {
    const supervisor::TravelStationsParams st =
        s.stations == "prototype" ? supervisor::PrototypeTravelStations() : supervisor::FieldTravelStations();
    // Only the stations near the hook's travel: a far one would squash the figure's scale.
    const std::vector<double>& x = log.Column("hook_position");
    const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
    const double margin = std::max(0.3, 2.0 * (*hi - *lo));
    for (const auto& [name, at] : std::vector<std::pair<std::string, double>>{
             {"TTL", st.ttl}, {"TTS", st.tts}, {"DTS", st.dts}, {"DTL", st.dtl}}) {
      if (at >= *lo - margin && at <= *hi + margin) levels.push_back({name + " (station)", at});
    }
  }
  return levels;
}

// The rig's speed limit a run went past (the drawworks' max_hook_speed, the top drive's
// max_rotary_speed), on the side it went past: the envelope warning said so, the figure did not.
std::vector<Level> EnvelopeLevels(const SimulateSpec& spec, const std::string& signal,
                                  const std::vector<const sim::SignalLog*>& logs) {
  const double limit = signal == "hook_speed"        ? spec.rig.params.max_hook_speed
                       : signal == "top_drive_speed" ? spec.rig.params.max_rotary_speed
                                                     : NAN;
  std::vector<Level> levels;
  if (!(limit > 0.0)) return levels;
  double lo = 0.0, hi = 0.0;
  for (const sim::SignalLog* log : logs) {
    if (log->Find(signal) < 0) continue;
    for (double v : log->Column(signal)) {
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  // The envelope warning (and the ISE figure's "outside the envelope") counts a speed beyond
  // kOverspeedFactor times it: said, so that a case past the line but not flagged reads right.
  const std::string tolerance = "; flagged beyond " + FormatNumber(loop::kOverspeedFactor, 3) + "x";
  const std::string name = signal == "hook_speed" ? "the drawworks' maximum (max_hook_speed" + tolerance + ")"
                                                  : "the top drive's maximum (max_rotary_speed" + tolerance + ")";
  // Grey: in an overlay an automatic colour was a case's (SMC's brown), and black is the reference's.
  if (hi > limit) levels.push_back({name, limit, PlotColour::kGrey});
  if (lo < -limit) levels.push_back({name, -limit, PlotColour::kGrey});
  return levels;
}

// The overspeed threshold the emergency-stop chart tripped on, on the side the hook was moving when
// it did (black, as on the stop's own figure): beside the grey envelope line alone, a stop at
// 150 ft/min under a 120 ft/min line read as a late trip.
std::vector<Level> TripLevels(const SimulateSpec& spec, const std::string& signal, const loop::CaseResult& r) {
  std::vector<Level> levels;
  const double limit = spec.faults.stops.overspeed_limit;
  if (signal != "hook_speed" || !std::isfinite(limit) || r.log.Find("hook_speed") < 0 || r.log.rows() == 0) return levels;
  for (const supervisor::TransitionRecord& t : r.transitions) {
    if (t.machine != "emergency_stops" || t.cause.find("overspeed") == std::string::npos) continue;
    const std::vector<double>& time = r.log.time();
    const size_t at = std::min<size_t>(std::lower_bound(time.begin(), time.end(), t.time_s) - time.begin(), time.size() - 1);
    levels.push_back({"overspeed trip limit", r.log.Column("hook_speed")[at] < 0.0 ? -limit : limit, PlotColour::kBlack});
    break;
  }
  return levels;
}

// The levels of `signal` as dashed lines across the run, labelled with their value, on `axis`.
PlotSeries LevelLine(const Level& l, const std::string& unit, double t0, double t1, PlotAxis axis) {
  const double v = unit.empty() ? l.value : units::FromSi(l.value, unit);
  PlotSeries line{l.label + " " + FormatNumber(v, 4) + (unit.empty() ? "" : " " + unit), {t0, t1}, {v, v}};
  line.dashed = true;
  line.axis = axis;
  line.colour = l.colour;
  return line;
}

void AddLevels(const std::vector<Level>& levels, const sim::SignalLog& log, const std::string& unit,
               PlotAxis axis, PlotSpec& ps) {
  for (const Level& l : levels) ps.series.push_back(LevelLine(l, unit, log.time().front(), log.time().back(), axis));
}

// The emergency-stop chart's transitions as vertical lines across the main panel (the first
// purple, later ones orange, as on the stop's own figures): a full-run figure of a stop job showed
// the hook slowing with nothing to say why or when.
void AddStopMarkers(const CaseResult& r, PlotSpec& ps) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : ps.series) {
    if (s.axis != PlotAxis::kY1) continue;
    for (double y : s.y) {
      if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
    }
  }
  if (!(hi > lo)) return;
  bool first = true;
  for (const supervisor::TransitionRecord& t : r.transitions) {
    if (t.machine != "emergency_stops") continue;
    PlotSeries m{"stop at " + FormatNumber(t.time_s, 4) + " s: " + (t.to == "normal" ? "reset" : t.cause + " -> " + t.to),
                 {t.time_s, t.time_s}, {lo, hi}};
    m.dashed = true;
    m.colour = first ? PlotColour::kPurple : PlotColour::kOrange;
    first = false;
    ps.series.push_back(std::move(m));
  }
}

// The friction phase is a state, 0 stick, 1 stick-slip transient, 2 slip: on a fixed scale with
// room around its levels (a run that stays in one phase would otherwise lie on the frame), named,
// and held between samples.
void PhaseAxis(const std::vector<std::string>& signals, PlotSpec& ps) {
  if (!std::all_of(signals.begin(), signals.end(), [](const std::string& s) { return s == "friction_phase"; })) return;
  ps.y_range = std::pair{-0.3, 2.3};
  ps.y_label = "friction phase [1]: 0 stick, 1 stick-slip transient, 2 slip";
  ps.steps = true;
}

// `s` from time `from` on, the first point interpolated at `from` (a two-point level line keeps its length).
PlotSeries From(const PlotSeries& s, double from) {
  PlotSeries cut = s;
  cut.x.clear(), cut.y.clear();
  for (size_t k = 0; k < s.x.size(); ++k) {
    if (!(s.x[k] >= from)) continue;
    if (cut.x.empty() && k > 0 && s.x[k] > from && s.x[k - 1] < from) {
      const double a = (from - s.x[k - 1]) / (s.x[k] - s.x[k - 1]);
      cut.x.push_back(from);
      cut.y.push_back(s.y[k - 1] + a * (s.y[k] - s.y[k - 1]));
    }
    cut.x.push_back(s.x[k]);
    cut.y.push_back(s.y[k]);
  }
  return cut;
}

// The range {min, max} of the finite values of the main panel's left axis at times ≥ `from`.
std::pair<double, double> RangeFrom(const PlotSpec& ps, double from) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : ps.series) {
    if (s.axis != PlotAxis::kY1) continue;
    for (size_t k = 0; k < s.x.size(); ++k) {
      if (s.x[k] >= from && std::isfinite(s.y[k])) lo = std::min(lo, s.y[k]), hi = std::max(hi, s.y[k]);
    }
  }
  return {lo, hi};
}

// Appends `ps` as `stem + suffix`, and its zoom from `from` on as `stem_steady + suffix` if a
// start-up spike sets its scale: the largest magnitude before `from` is over 20 times any after
// it, so that the rest of the run fills under 30 of the panel's 560 px. (A step to a level that
// then holds is not a spike: the level sets the scale.)
void AddFigure(const std::string& stem, const std::string& suffix, PlotSpec ps, double from,
               std::vector<SimulateFigure>& figures) {
  const auto [lo, hi] = RangeFrom(ps, -INFINITY);
  const auto [steady_lo, steady_hi] = RangeFrom(ps, from);
  const double peak = std::max(std::abs(lo), std::abs(hi)), steady = std::max(std::abs(steady_lo), std::abs(steady_hi));
  const bool zoom = !ps.y_range && std::isfinite(steady) && steady_hi > steady_lo && 20.0 * steady < peak;
  if (zoom) {
    PlotSpec z = ps;
    z.title += " (from t = " + FormatNumber(from, 3) + " s: the start-up transient left out)";
    z.series.clear();
    for (const PlotSeries& s : ps.series) {
      PlotSeries cut = From(s, from);
      if (!cut.x.empty()) z.series.push_back(std::move(cut));
    }
    figures.push_back({stem + suffix, std::move(ps)});
    figures.push_back({stem + "_steady" + suffix, std::move(z)});
    return;
  }
  figures.push_back({stem + suffix, std::move(ps)});
}

PlotSpec TimeFigure(const std::string& title, const std::string& y_label) {
  PlotSpec ps;
  ps.title = title;
  ps.x_label = "time [s]";
  ps.y_label = y_label;
  return ps;
}

// The per-case figure of request `p`: its signals in their unit, a second dimension on the right
// axis, references dashed with their error below, the supervisor's levels.
PlotSpec CaseFigure(const SimulateSpec& spec, const PlotRequest& p, const CaseResult& r, const std::string& title) {
  PlotSpec ps = TimeFigure(title, "");
  std::vector<std::string> shown;
  for (const std::string& sig : p.signals) {
    if (r.log.Find(sig) >= 0) shown.push_back(sig);
  }
  // The dimensions in order of appearance: one is the left axis; a second the right one.
  std::vector<std::string> dims;
  for (const std::string& sig : shown) {
    const std::string u = DisplayUnit(r.log, sig, p.unit);
    if (std::find(dims.begin(), dims.end(), u) == dims.end()) dims.push_back(u);
  }
  const bool two_axes = dims.size() == 2;
  auto axis_of = [&](const std::string& sig) {
    return two_axes && DisplayUnit(r.log, sig, p.unit) == dims[1] ? PlotAxis::kY2 : PlotAxis::kY1;
  };
  auto label_of = [&](const std::string& unit) {
    std::string names;
    for (const std::string& sig : shown) {
      if (DisplayUnit(r.log, sig, p.unit) == unit) names += (names.empty() ? "" : ", ") + sig;
    }
    return names + " [" + unit + "]";
  };
  if (two_axes) {
    ps.y_label = label_of(dims[0]);
    ps.y2_label = label_of(dims[1]);
  } else if (dims.size() == 1 && shown.size() <= 3) {
    // What is plotted, not only its unit ("[ft/min]" said neither).
    ps.y_label = label_of(dims[0]);
  } else {
    std::string all;
    for (const std::string& u : dims) all += (all.empty() ? "" : ", ") + u;
    ps.y_label = "[" + all + "]";
  }
  // The hook's sign convention, which a hoist shown as a falling curve needs (x and v positive down).
  if (std::any_of(shown.begin(), shown.end(), [](const std::string& s) { return s.rfind("hook_speed", 0) == 0 || s.rfind("hook_position", 0) == 0; })) {
    ps.y_label += " (+ down)";
  }
  for (const std::string& sig : shown) {
    PlotSeries s = SeriesOf(r.log, sig, p.unit, sig);
    s.axis = axis_of(sig);
    ps.series.push_back(std::move(s));
    // Where the signal that follows a reference is plotted too, the error goes in the lower panel:
    // at the scale of the response the two lines cover each other.
    for (const std::string& follower : FollowersOf(sig)) {
      if (std::find(shown.begin(), shown.end(), follower) == shown.end()) continue;
      AddTrackingError(r.log, sig, follower, p.unit, DisplayUnit(r.log, sig, p.unit), ps);
      break;
    }
    AddLevels(SupervisorLevels(spec.supervision, sig, r.log), r.log, p.unit, axis_of(sig), ps);
    AddLevels(EnvelopeLevels(spec, sig, {&r.log}), r.log, p.unit, axis_of(sig), ps);
    AddLevels(TripLevels(spec, sig, r), r.log, p.unit, axis_of(sig), ps);
  }
  PhaseAxis(shown, ps);
  AddStopMarkers(r, ps);
  return ps;
}

// Each case's colour in the overlays and the small multiples: a controller of the thesis's by its
// name, the same in every job (FEL1 was orange in one job and green in the next, by its place in
// each), the other cases by their place among the colours no named one took.
std::vector<PlotColour> CaseColours(const std::vector<CaseResult>& results) {
  static const std::vector<std::pair<std::string, PlotColour>> kNamed = {
      {"CPID", PlotColour::kBlue},  {"ADRC", PlotColour::kRed},    {"LSC", PlotColour::kGreen}, {"FEL1", PlotColour::kOrange},
      {"FEL2", PlotColour::kPurple}, {"SMC", PlotColour::kBrown}, {"PI", PlotColour::kPink}};
  static constexpr std::array kCycle = {PlotColour::kBlue,   PlotColour::kRed,    PlotColour::kGreen,
                                        PlotColour::kOrange, PlotColour::kPurple, PlotColour::kBrown,
                                        PlotColour::kPink,   PlotColour::kCyan,   PlotColour::kOlive};
  std::vector<PlotColour> colours(results.size(), PlotColour::kAuto);
  std::vector<PlotColour> taken;
  for (size_t i = 0; i < results.size(); ++i) {
    for (const auto& [name, colour] : kNamed) {
      if (results[i].label == name) colours[i] = colour, taken.push_back(colour);
    }
  }
  size_t next = 0;
  for (PlotColour& c : colours) {
    if (c != PlotColour::kAuto) continue;
    // The first colour of the cycle no named case holds (all taken: round again).
    for (size_t tries = 0; tries < kCycle.size(); ++tries, ++next) {
      if (std::find(taken.begin(), taken.end(), kCycle[next % kCycle.size()]) == taken.end()) break;
    }
    c = kCycle[next++ % kCycle.size()];
  }
  return colours;
}

}  // namespace

std::vector<PlotSeries> EnvelopeLines(const SimulateSpec& spec, const std::string& signal, const sim::SignalLog& log,
                                      const std::string& unit, double t0, double t1, PlotAxis axis) {
  std::vector<PlotSeries> lines;
  for (const Level& l : EnvelopeLevels(spec, signal, {&log})) lines.push_back(LevelLine(l, unit, t0, t1, axis));
  return lines;
}

std::vector<SimulateFigure> SimulateFigures(const SimulateSpec& spec, const PlotRequest& p,
                                            const std::vector<CaseResult>& results) {
  std::vector<SimulateFigure> figures;
  if (results.empty()) return figures;
  const double steady_from = std::max(kSteadyFrom, spec.analysis_from);
  // An overlay of one case is that case's figure (it was dropped without a word).
  if (!p.overlay_cases || results.size() < 2) {
    for (const CaseResult& r : results) {
      if (r.log.rows() == 0) continue;
      const std::string title = p.title + (results.size() > 1 ? " (" + r.label + ")" : "");
      AddFigure(p.file, r.file_suffix, CaseFigure(spec, p, r, title), steady_from, figures);
    }
    return figures;
  }
  const sim::SignalLog& first = results.front().log;
  const std::string& signal = p.signals[0];
  const std::string unit_label = !p.unit.empty()               ? p.unit
                                 : first.Find(signal) >= 0 ? first.unit(first.Find(signal))
                                                           : "";
  PlotSpec ps = TimeFigure(p.title, signal + " [" + unit_label + "]");
  // The reference every case follows, where the signal has one, only where it is the same in
  // every case: a supervisor's shaped reference differs per case.
  const std::string reference = ReferenceOf(signal);
  bool shared = first.Find(reference) >= 0;
  for (const CaseResult& r : results) {
    shared = shared && r.log.Find(reference) >= 0 && r.log.Column(reference) == first.Column(reference);
  }
  if (shared) {
    ps.series.push_back(SeriesOf(first, reference, p.unit, reference));
    ps.series.back().colour = PlotColour::kBlack;  // the case colours below are the cases'
  }
  // The widest-swinging case drawn first and the tightest last, on top: drawn in case order, a
  // chattering FEL1 band covered the three controllers that track within it.
  const std::vector<PlotColour> colours = CaseColours(results);
  std::vector<std::pair<double, PlotSeries>> cases;
  for (size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    if (r.log.Find(signal) < 0) continue;
    PlotSeries series = SeriesOf(r.log, signal, p.unit, r.label);
    series.colour = colours[i];
    double lo = INFINITY, hi = -INFINITY;
    for (size_t k = 0; k < series.y.size(); ++k) {
      if (series.x[k] >= steady_from && std::isfinite(series.y[k])) lo = std::min(lo, series.y[k]), hi = std::max(hi, series.y[k]);
    }
    cases.emplace_back(hi > lo ? hi - lo : 0.0, std::move(series));
  }
  std::stable_sort(cases.begin(), cases.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (auto& [spread, series] : cases) ps.series.push_back(std::move(series));
  std::vector<const sim::SignalLog*> logs;
  for (const CaseResult& r : results) logs.push_back(&r.log);
  AddLevels(EnvelopeLevels(spec, signal, logs), first, p.unit, PlotAxis::kY1, ps);
  PhaseAxis(p.signals, ps);
  AddFigure(p.file, "", std::move(ps), steady_from, figures);
  // Small multiples: one case that swings wide sets the overlay's scale and hides the others,
  // so the cases' tracking errors are drawn one panel each (the overlay's six controllers' responses
  // lay on one another), each on its own scale with its RMS beside it (on one scale FEL1's
  // chatter flattened the three controllers that track within it to zero lines; the ranking is
  // the ISE figure's), and each case also gets its own figure with its reference and its error.
  if (results.size() >= 3) {
    PlotSpec errors = TimeFigure(p.title + ": each case's error (reference - " + signal + "), each on its own scale",
                                 "error [" + unit_label + "]");
    errors.panel_own_y_range = true;
    for (size_t i = 0; i < results.size(); ++i) {
      const CaseResult& r = results[i];
      if (r.log.Find(signal) < 0 || r.log.Find(reference) < 0) continue;
      PlotSpec one;
      AddTrackingError(r.log, reference, signal, p.unit, unit_label, one);
      PlotSeries error = std::move(one.series.front());
      error.label.clear();  // the panel's label names the case
      error.axis = PlotAxis::kY1;
      error.colour = colours[i];
      error.panel = errors.panel_labels.size();
      double sum = 0.0;
      size_t n = 0;
      for (double e : error.y) {
        if (std::isfinite(e)) sum += e * e, ++n;
      }
      // Over the whole run, as the zoom that copies this figure says too.
      errors.panel_labels.push_back(r.label + "\nRMS (whole run)\n" + FormatNumber(n > 0 ? std::sqrt(sum / static_cast<double>(n)) : NAN, 3));
      errors.series.push_back(std::move(error));
    }
    if (errors.panel_labels.size() >= 3) AddFigure(p.file + "_error_by_case", "", std::move(errors), steady_from, figures);
    for (size_t i = 0; i < results.size(); ++i) {
      const CaseResult& r = results[i];
      if (r.log.Find(signal) < 0) continue;
      PlotSpec one = TimeFigure(p.title + " (" + r.label + ")", signal + " [" + unit_label + "]");
      // The case's colour, as in the overlay; the reference black, as there.
      if (r.log.Find(reference) >= 0) {
        one.series.push_back(SeriesOf(r.log, reference, p.unit, reference));
        one.series.back().colour = PlotColour::kBlack;
      }
      one.series.push_back(SeriesOf(r.log, signal, p.unit, signal));
      one.series.back().colour = colours[i];
      AddLevels(EnvelopeLevels(spec, signal, {&r.log}), r.log, p.unit, PlotAxis::kY1, one);
      if (r.log.Find(reference) >= 0) {
        AddTrackingError(r.log, reference, signal, p.unit, unit_label, one);
        one.series.front().colour = colours[i];
      }
      PhaseAxis(p.signals, one);
      AddFigure(p.file, r.file_suffix, std::move(one), steady_from, figures);
    }
  }
  return figures;
}

std::vector<SimulateFigure> CaseMeasureFigures(const std::vector<CaseResult>& results,
                                               const std::vector<bool>& outside_envelope) {
  std::vector<SimulateFigure> figures;
  if (results.size() < 2) return figures;
  std::vector<std::string> names;
  for (const CaseResult& r : results) names.push_back(r.label);
  const auto loop_figure = [&](bool CaseResult::*has, metrics::Performance CaseResult::*m, const char* file,
                               const std::string& what, const std::string& unit) {
    if (!(results.front().*has)) return;
    std::vector<double> within, outside;
    for (size_t i = 0; i < results.size(); ++i) {
      const bool out = i < outside_envelope.size() && outside_envelope[i];
      (out ? outside : within).push_back((results[i].*m).ise);
      (out ? within : outside).push_back(NAN);
    }
    std::vector<CategorySeries> series = {{"ISE", within, PlotColour::kBlue}};
    const bool any_outside = std::any_of(outside.begin(), outside.end(), [](double v) { return !std::isnan(v); });
    const bool any_within = std::any_of(within.begin(), within.end(), [](double v) { return !std::isnan(v); });
    if (any_outside) {
      // A legend entry only for what is drawn (every case outside listed "within" with no marker).
      series[0].label = "ISE, within the rig's envelope";
      series.push_back({"ISE, outside the rig's envelope (saturated or overspeed: report.md)", outside, PlotColour::kRed,
                        PlotMarker::kCircle});
      if (!any_within) series.erase(series.begin());
    }
    figures.push_back({file, CategoryFigure("ISE (5.83) of the " + what + " error, every case", "case",
                                            "ISE [(" + unit + ")^2.s]", names, series)});
  };
  loop_figure(&CaseResult::has_hoist, &CaseResult::hoist, kHookIseByCaseFile, "hook speed", "m/s");
  loop_figure(&CaseResult::has_rotary, &CaseResult::rotary, kTopDriveIseByCaseFile, "top-drive speed", "rad/s");
  return figures;
}

}  // namespace derrick::app
