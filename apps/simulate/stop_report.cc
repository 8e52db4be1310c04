#include "simulate/stop_report.h"

#include <algorithm>
#include <cmath>

#include "derrick/units/units.h"
#include "simulate/simulate_figures.h"
#include "support/number_format.h"

namespace derrick::app {
namespace {

nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// The rows of the log inside [t0, t1] of column `name`, scaled.
PlotSeries Window(const sim::SignalLog& log, const std::string& name, double t0, double t1, double scale,
                  double offset, const std::string& label) {
  PlotSeries ps;
  ps.label = label;
  const std::vector<double>& y = log.Column(name);
  for (size_t k = 0; k < log.rows(); ++k) {
    if (log.time()[k] < t0 || log.time()[k] > t1) continue;
    ps.x.push_back(log.time()[k]);
    ps.y.push_back((y[k] - offset) * scale);
  }
  return ps;
}

// A dashed vertical line at time t across [lo, hi] of `axis`.
PlotSeries Marker(const std::string& label, double t, double lo, double hi, PlotColour colour, PlotAxis axis) {
  PlotSeries m{label, {t, t}, {lo, hi}};
  m.dashed = true;
  m.colour = colour;
  m.axis = axis;
  return m;
}

std::pair<double, double> RangeOf(const std::vector<PlotSeries>& series, PlotAxis axis) {
  double lo = INFINITY, hi = -INFINITY;
  for (const PlotSeries& s : series) {
    if (s.axis != axis) continue;
    for (double v : s.y) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (!(lo < hi)) lo -= 1.0, hi += 1.0;
  return {lo, hi};
}

// Whether the stop's trigger or one of its escalations has `cause` in its text (the chart's
// names: "overspeed", "topdrive torque above limit", "hook load below minimum").
bool TrippedOn(const loop::StopAnalysis& s, const std::string& cause) {
  bool tripped = s.cause.find(cause) != std::string::npos;
  for (const supervisor::TransitionRecord& e : s.escalations) tripped = tripped || e.cause.find(cause) != std::string::npos;
  return tripped;
}

// The threshold a stop tripped on as a dashed level across [t0, t1] of `axis`, black like the
// travel limit (orange and grey are the chart's transitions: an orange limit read as an escalation).
PlotSeries LimitLine(const std::string& label, double value, double t0, double t1, PlotAxis axis) {
  PlotSeries limit{label, {t0, t1}, {value, value}};
  limit.dashed = true;
  limit.colour = PlotColour::kBlack;
  limit.axis = axis;
  return limit;
}

// The trigger and the rest as vertical lines over each panel's data.
void AddMarkers(const loop::StopAnalysis& s, PlotSpec& ps) {
  std::vector<PlotSeries> markers;
  for (PlotAxis axis : {PlotAxis::kY1, PlotAxis::kLower}) {
    const auto [lo, hi] = RangeOf(ps.series, axis);
    const bool first = axis == PlotAxis::kY1;
    // Purple, not red: the reference the stop bounds is red dashed and jumps at the same instant.
    markers.push_back(Marker(first ? "trigger: " + s.cause + " -> " + s.category : "", s.trigger_time, lo, hi,
                             PlotColour::kPurple, axis));
    for (const supervisor::TransitionRecord& e : s.escalations) {
      markers.push_back(Marker(first ? "then " + FormatNumber(e.time_s, 4) + " s: " + e.cause + " -> " + e.to : "",
                               e.time_s, lo, hi, PlotColour::kOrange, axis));
    }
    if (s.came_to_rest) {
      markers.push_back(Marker(first ? "at rest (+" + FormatNumber(s.rest_time, 3) + " s)" : "",
                               s.trigger_time + s.rest_time, lo, hi, PlotColour::kGrey, axis));
    }
  }
  for (PlotSeries& m : markers) ps.series.push_back(std::move(m));
}

}  // namespace

std::optional<loop::StopAnalysis> AnalyseCaseStop(const SimulateSpec& spec, const loop::CaseResult& r) {
  if (!spec.faults.enabled) return std::nullopt;
  return loop::AnalyseStop(r.log, r.transitions, spec.faults.stops.standstill_speed, spec.faults.top_limit,
                           spec.faults.bottom_limit);
}

nlohmann::json StopJson(const loop::StopAnalysis& s) {
  return {{"trigger_time_s", s.trigger_time},
          {"cause", s.cause},
          {"category", s.category},
          {"final_category", s.final_category},
          {"hook_speed_at_trigger_m_per_s", s.speed_at_trigger},
          {"hook_position_at_trigger_m", s.position_at_trigger},
          {"came_to_rest", s.came_to_rest},
          {"time_to_rest_s", NumberOrNull(s.rest_time)},
          {"stopping_distance_m", NumberOrNull(s.stopping_distance)},
          {"peak_excursion_m", s.peak_excursion},
          {"peak_deceleration_m_per_s2", s.peak_deceleration},
          {"distance_to_travel_limit_m", NumberOrNull(s.distance_to_limit)},
          {"travel_limits_m", {{"TTL", NumberOrNull(s.top_limit)}, {"DTL", NumberOrNull(s.bottom_limit)}}},
          {"hook_position_range_m", {s.min_position, s.max_position}},
          {"within_travel_limits", s.within_travel_limits},
          {"min_line_pull_after_trigger_N", NumberOrNull(s.min_line_pull)},
          {"lines_slacken", s.min_line_pull < 0.0},
          {"top_drive_time_to_rest_s", NumberOrNull(s.top_drive_rest_time)}};
}

std::vector<std::string> StopWarnings(const loop::StopAnalysis& s, const std::string& label) {
  std::vector<std::string> w;
  if (!s.came_to_rest) {
    w.push_back(label + ": the hook did not come to rest after the " + s.final_category + " stop at " +
                FormatNumber(s.trigger_time, 4) + " s (it moved " + FormatNumber(s.stopping_distance, 3) +
                " m by the end of the run)");
  }
  if (!s.within_travel_limits) {
    w.push_back(label + ": the hook left the travel limits (positions " + FormatNumber(s.min_position, 5) + " ... " +
                FormatNumber(s.max_position, 5) + " m; TTL " + FormatNumber(s.top_limit, 5) + ", DTL " +
                FormatNumber(s.bottom_limit, 5) + " m)");
  }
  if (s.min_line_pull < 0.0) {
    w.push_back(label + ": in the stop the lines' pull on the hook fell to " + FormatNumber(s.min_line_pull / 1e3, 4) +
                " kN: the model's lines are rigid, a rig's would slacken (the drum stopped faster than gravity "
                "stops the load)");
  }
  return w;
}

const std::vector<std::string>& StopRowHeaders() {
  static const std::vector<std::string> h = {
      "case",           "trigger [s]",           "cause",         "category",         "speed [ft/min]",
      "to rest [s]",    "stopping distance [m]", "peak excursion [m]", "to limit [m]",  "peak decel. [m/s^2]",
      "within limits",  "min line pull [kN]"};
  return h;
}

std::vector<std::string> StopRow(const loop::StopAnalysis& s, const std::string& label) {
  const auto num = [](double v, int digits) { return std::isfinite(v) ? FormatNumber(v, digits) : std::string("-"); };
  return {label,
          FormatNumber(s.trigger_time, 5),
          s.cause,
          s.category == s.final_category ? s.category : s.category + " -> " + s.final_category,
          num(s.speed_at_trigger / units::kFeetPerMinute, 4),
          s.came_to_rest ? num(s.rest_time, 4) : "not at rest",
          num(s.stopping_distance, 4),
          num(s.peak_excursion, 4),
          num(s.distance_to_limit, 4),
          num(s.peak_deceleration, 4),
          s.within_travel_limits ? "yes" : "NO",
          num(s.min_line_pull / 1e3, 4)};
}

std::vector<SimulateFigure> StopFigures(const SimulateSpec& spec, const loop::CaseResult& r,
                                        const loop::StopAnalysis& s) {
  const sim::SignalLog& log = r.log;
  if (log.rows() == 0) return {};
  // Around the stop: before the trigger half as long as the stop took (to see the motion it
  // stopped), after the rest as long again (to see that it stays at rest).
  const double took = s.came_to_rest ? s.rest_time : log.time().back() - s.trigger_time;
  // The earliest injected fault within 5 s of the trigger is in the window too: a frozen encoder
  // that trips the chart only when the driller slows shows its cause 0.8 s before the stop.
  double first_fault = s.trigger_time;
  const loop::FaultSchedule& f = spec.faults;
  for (const loop::TimedFault* fault : {&f.emergency_button, &f.power_loss, &f.joystick_fault, &f.overload, &f.slack_cable,
                                        &f.overspeed, &f.station_passed, &f.sensor_freeze}) {
    if (fault->Injected() && fault->time < first_fault && fault->time > s.trigger_time - 5.0) first_fault = fault->time;
  }
  const double t0 = std::max(log.time().front(), std::min(s.trigger_time - std::max(0.1, 0.5 * took), first_fault - 0.1));
  const double t1 = s.came_to_rest ? std::min(log.time().back(), s.trigger_time + 2.0 * s.rest_time + 0.1) : log.time().back();
  const std::string where = r.label.empty() ? "" : " (" + r.label + ")";
  std::vector<SimulateFigure> figures;

  PlotSpec speed{"Emergency stop" + where + ": " + s.cause + " -> " + s.category +
                     (s.final_category != s.category ? ", escalated to " + s.final_category : "") + ", at rest " +
                     (s.came_to_rest ? "after " + FormatNumber(s.rest_time, 3) + " s and " +
                                           FormatNumber(s.stopping_distance, 3) + " m" +
                                           // An overshoot that settles back: how far it went, too.
                                           (s.peak_excursion > 1.1 * s.stopping_distance + 1e-6
                                                ? " (" + FormatNumber(s.peak_excursion, 3) + " m at most)"
                                                : "")
                                     : "never"),
                 "time [s]", "hook speed [ft/min]", "", {}};
  PlotSeries v = Window(log, "hook_speed", t0, t1, 1.0 / units::kFeetPerMinute, 0.0, "hook speed");
  speed.series.push_back(v);
  if (log.Find("hook_speed_reference") >= 0) {
    PlotSeries ref = Window(log, "hook_speed_reference", t0, t1, 1.0 / units::kFeetPerMinute, 0.0,
                            "hook speed reference (bounded by the stop)");
    ref.dashed = true;
    speed.series.push_back(ref);
  }
  // A frozen speed sensor: what the chart and the loop read beside the true speed, the parting of
  // the two being what the job is about.
  if (f.frozen == loop::FrozenSensor::kHookSpeed && log.Find("hook_speed_reading") >= 0) {
    PlotSeries reading = Window(log, "hook_speed_reading", t0, t1, 1.0 / units::kFeetPerMinute, 0.0,
                                "hook speed as the frozen encoder reads it");
    reading.dashed = true;
    reading.colour = PlotColour::kBrown;  // not the grey of "at rest"
    speed.series.push_back(reading);
  }
  if (f.sensor_freeze.Injected() && f.sensor_freeze.time >= t0) {
    const auto [lo, hi] = RangeOf(speed.series, PlotAxis::kY1);
    speed.series.push_back(Marker("sensor frozen at " + FormatNumber(f.sensor_freeze.time, 4) + " s", f.sensor_freeze.time,
                                  lo, hi, PlotColour::kCyan, PlotAxis::kY1));
  }
  // The threshold a stop tripped on, where it is a speed: the overspeed limit, either sign.
  if (TrippedOn(s, "overspeed") && std::isfinite(f.stops.overspeed_limit)) {
    // On the side the hook was moving (the other would only stretch the axis).
    const double v = (s.speed_at_trigger < 0 ? -1.0 : 1.0) * f.stops.overspeed_limit / units::kFeetPerMinute;
    speed.series.push_back(LimitLine("overspeed trip limit (" + FormatNumber(v, 4) + " ft/min)", v, t0, t1, PlotAxis::kY1));
  }
  // The drawworks' maximum speed where the hook went past it in the run (the whole log, as the
  // full-run figure decides), as there: the run's envelope warning names it, and without it the
  // figure showed one of the two lines.
  for (PlotSeries& line : EnvelopeLines(spec, "hook_speed", log, "ft/min", t0, t1, PlotAxis::kY1)) {
    speed.series.push_back(std::move(line));
  }
  PlotSeries travel = Window(log, "hook_position", t0, t1, 1.0, s.position_at_trigger,
                             "hook position - position at the trigger");
  travel.axis = PlotAxis::kLower;
  travel.colour = PlotColour::kGreen;  // pinned: an automatic colour moved with the series above it
  speed.series.push_back(travel);
  speed.lower_label = "travel [m] (+ down)";
  // The limit the hook was heading for, when it is near enough to read the travel against it.
  if (std::isfinite(s.distance_to_limit) && s.distance_to_limit < 5.0 * std::max(s.stopping_distance, 0.01)) {
    const double at = s.speed_at_trigger < 0 ? -s.distance_to_limit : s.distance_to_limit;
    PlotSeries limit{std::string(s.speed_at_trigger < 0 ? "TTL" : "DTL") + " (travel limit)", {t0, t1}, {at, at}};
    limit.dashed = true;
    limit.colour = PlotColour::kBlack;
    limit.axis = PlotAxis::kLower;
    speed.series.push_back(limit);
  }
  AddMarkers(s, speed);
  figures.push_back({"emergency_stop" + r.file_suffix, std::move(speed)});

  // The drum torques: the motors' (through the gearbox) and what the brake can carry.
  const std::string motor = log.Find("motor_torque") >= 0 ? "motor_torque" : "drawworks_torque";
  if (log.Find(motor) >= 0 && log.Find("brake_capacity") >= 0) {
    PlotSpec torques{"Drum torques in the stop" + where + ": the motors' and the brake's capacity", "time [s]",
                     "drum torque [kN.m]", "", {}};
    torques.series.push_back(Window(log, motor, t0, t1, spec.rig.params.rg / 1e3, 0.0, "motors (" + motor + " x RG)"));
    PlotSeries brake = Window(log, "brake_capacity", t0, t1, 1e-3, 0.0, "brake capacity");
    brake.dashed = true;
    torques.series.push_back(brake);
    PlotSeries load = Window(log, "hook_load_reading", t0, t1, 1e-3, 0.0, "hook load (load cell)");
    load.axis = PlotAxis::kLower;
    torques.series.push_back(load);
    torques.lower_label = "hook load [kN]";
    // A slack cable stops on the hook load falling below the minimum: the level it crossed.
    if (TrippedOn(s, "hook load below minimum") && std::isfinite(f.stops.min_hook_load)) {
      const double at = f.stops.min_hook_load / 1e3;
      torques.series.push_back(LimitLine("minimum hook load (" + FormatNumber(at, 4) + " kN)", at, t0, t1, PlotAxis::kLower));
    }
    AddMarkers(s, torques);
    figures.push_back({"emergency_stop_torques" + r.file_suffix, std::move(torques)});
  }

  // The top drive, which every category ramps down, over its own (longer) time to rest.
  if (log.Find("top_drive_speed") >= 0 && log.Find("top_drive_torque") >= 0) {
    const double took_top = std::isfinite(s.top_drive_rest_time) ? s.top_drive_rest_time : log.time().back() - s.trigger_time;
    const double u0 = std::max(log.time().front(), s.trigger_time - std::max(0.1, 0.25 * took_top));
    const double u1 = std::min(log.time().back(), s.trigger_time + 1.25 * took_top + 0.1);
    PlotSpec top{"Top drive in the stop" + where + ": at rest " +
                     (std::isfinite(s.top_drive_rest_time) ? "after " + FormatNumber(s.top_drive_rest_time, 3) + " s" : "never"),
                 "time [s]", "speed [rpm]", "", {}};
    top.series.push_back(Window(log, "top_drive_speed", u0, u1, 1.0 / units::kRpm, 0.0, "top-drive speed"));
    if (log.Find("rotary_speed_reference") >= 0) {
      PlotSeries ref = Window(log, "rotary_speed_reference", u0, u1, 1.0 / units::kRpm, 0.0, "reference (ramped by the stop)");
      ref.dashed = true;
      top.series.push_back(ref);
    }
    PlotSeries torque = Window(log, "top_drive_torque", u0, u1, 1e-3, 0.0, "top-drive motor torque");
    torque.axis = PlotAxis::kLower;
    // The operator's torque limit the stop tripped on, on the side the torque ran to.
    const bool over_torque = TrippedOn(s, "topdrive torque above limit") && std::isfinite(f.stops.topdrive_torque_limit);
    const auto [low_torque, high_torque] = RangeOf({torque}, PlotAxis::kLower);
    const double side = std::abs(low_torque) > std::abs(high_torque) ? -1.0 : 1.0;
    top.series.push_back(std::move(torque));
    top.lower_label = "torque [kN.m]";
    if (over_torque) {
      const double at = side * f.stops.topdrive_torque_limit / 1e3;
      top.series.push_back(LimitLine("top-drive torque limit (" + FormatNumber(at, 4) + " kN.m)", at, u0, u1, PlotAxis::kLower));
    }
    loop::StopAnalysis top_markers = s;
    top_markers.came_to_rest = std::isfinite(s.top_drive_rest_time);
    top_markers.rest_time = s.top_drive_rest_time;
    AddMarkers(top_markers, top);
    figures.push_back({"emergency_stop_top_drive" + r.file_suffix, std::move(top)});
  }
  return figures;
}

}  // namespace derrick::app
