#include "tune/tune_outputs.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <sstream>

#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/plot.h"
#include "support/summary.h"
#include "derrick/loop/envelope_check.h"
#include "support/warning.h"

namespace derrick::app {
nlohmann::json MetricsJson(const metrics::Performance& p, const std::string& unit) {
  return {{"ise_(" + unit + ")^2.s", p.ise},
          {"iae_" + unit + ".s", p.iae},
          {"itae_" + unit + ".s^2", p.itae},
          {"rmse_" + unit, p.rmse},
          {"rms_effort_N.m", p.rms_effort}};
}

namespace {

// A requirement's bound as a dashed level at `value` from `from` to `to` on `axis` (none when it
// would start after the end).
void AddBound(PlotSpec& ps, const std::string& label, double from, double to, double value, PlotColour colour, PlotAxis axis) {
  if (!(from < to)) return;
  PlotSeries b{label, {from, to}, {value, value}};
  b.dashed = true;
  b.colour = colour;
  b.axis = axis;
  ps.series.push_back(std::move(b));
}

// The tuned response as the signals EnvelopeWarnings reads: the loop's speed and its motor command.
sim::SignalLog EnvelopeLog(const TuneSpec& spec, const TuningResponse& r) {
  const bool vertical = spec.setup.kind == LoopKind::kVertical;
  sim::SignalLog log;
  log.Reset({vertical ? "hook_speed" : "top_drive_speed", vertical ? "drawworks_command" : "top_drive_command"},
            {vertical ? "m/s" : "rad/s", "N.m"}, static_cast<int64_t>(r.t.size()));
  for (size_t k = 0; k < r.t.size(); ++k) {
    const double row[] = {r.measurement[k], r.command[k]};
    log.Append(r.t[k], row);
  }
  return log;
}

// One colour per case in the response and the error figures, whatever else each one draws (the
// response has its reference first): "before" red, "after" green.
constexpr PlotColour kBeforeColour = PlotColour::kRed, kAfterColour = PlotColour::kGreen;

PlotSeries Pinned(PlotSeries s, PlotColour colour) {
  s.colour = colour;
  return s;
}

}  // namespace

TuningResponse SimulateInitialGains(const TuneSpec& spec, const TuningScenario& s, const std::string& where_text) {
  const std::string where = where_text + ": ";
  try {
    return SimulateTuningResponse(spec.setup, s, solvers::InitialValues(spec.parameters));
  } catch (const InputError& e) {
    // The controller refusing a gain is about the start, not the scenario: say which tuned gain.
    std::string start;
    const std::string what = e.what();
    const auto letter = [&](size_t i) { return i < what.size() && (std::isalnum(static_cast<unsigned char>(what[i])) || what[i] == '_'); };
    // The gain's name as a word of the message (a "p" inside "placement" is not the gain p).
    const auto named = [&](const std::string& name) {
      for (size_t at = what.find(name); at != std::string::npos; at = what.find(name, at + 1)) {
        if (!letter(at + name.size()) && !(at > 0 && letter(at - 1))) return true;
      }
      return false;
    };
    for (const solvers::BoundedParameter& p : spec.parameters) {
      if (!named(p.name)) continue;
      start = " (the start of the tuned gain '" + p.name + "' is " + FormatNumber(p.initial, 6) +
              ": its [[parameter]] initial, or [controller] " + p.name + ")";
      break;
    }
    throw InputError(where + "scenario '" + s.name + "' cannot be simulated with the initial gains: " + what + start);
  } catch (const DivergenceError& e) {
    throw InputError(where + "scenario '" + s.name + "' cannot be simulated with the initial gains: " + e.what() +
                     "; start from a stabilising gain set");
  }
}

std::string SpeedUnit(LoopKind kind) { return kind == LoopKind::kVertical ? "m/s" : "rad/s"; }

std::vector<BeforeAfter> SimulateAfter(const TuneSpec& spec, const std::vector<TuningScenario>& scenarios,
                                       const std::vector<int>& gain_set_of, std::vector<TuningResponse> before,
                                       const std::vector<std::vector<double>>& tuned) {
  std::vector<BeforeAfter> runs;
  for (size_t i = 0; i < scenarios.size(); ++i) {
    BeforeAfter r;
    r.scenario = &scenarios[i];
    r.before = std::move(before[i]);
    r.after = SimulateTuningResponse(spec.setup, scenarios[i], tuned[gain_set_of[i]]);
    runs.push_back(std::move(r));
  }
  return runs;
}

void WriteBeforeAfter(const TuneSpec& spec, const std::vector<BeforeAfter>& runs, OutputDirectory& dir,
                      nlohmann::json& summary, ReportBuilder& report, int max_plots) {
  const std::string unit = SpeedUnit(spec.setup.kind);
  nlohmann::json scenarios = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  size_t worst = 0;
  double worst_before = 0, worst_after = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const BeforeAfter& r = runs[i];
    const std::string csv = "responses_" + r.scenario->name + ".csv";
    scenarios.push_back({{"name", r.scenario->name},
                         {"pipes", r.scenario->pipes},
                         {"mass_factor", r.scenario->mass_factor},
                         {"friction_factor", r.scenario->friction_factor},
                         {"duration_s", r.scenario->duration},
                         {"weight", r.scenario->weight},
                         {"before", MetricsJson(r.before.performance, unit)},
                         {"after", MetricsJson(r.after.performance, unit)},
                         {"responses_csv", csv}});
    rows.push_back({r.scenario->name, FormatNumber(r.before.performance.ise, 5), FormatNumber(r.after.performance.ise, 5),
                    FormatNumber(r.before.performance.iae, 5), FormatNumber(r.after.performance.iae, 5),
                    FormatNumber(r.before.performance.rms_effort, 5), FormatNumber(r.after.performance.rms_effort, 5)});
    worst_before = std::max(worst_before, r.before.performance.ise);
    if (r.after.performance.ise >= worst_after) worst_after = r.after.performance.ise, worst = i;
  }
  summary["scenarios"] = scenarios;
  // The tuned loop inside the rig's envelope? Speeds far beyond it were rejected while tuning; a
  // command pinned at its limit, or an overspeed short of that, is said here (issue 13, item 14).
  std::vector<std::string> envelope;
  model::RigParams rig = spec.setup.rig.params;
  (spec.setup.kind == LoopKind::kVertical ? rig.drawworks_torque_max : rig.top_drive_torque_max) = spec.setup.torque_max;
  for (const BeforeAfter& r : runs) {
    for (const auto& [response, which] : {std::pair{&r.before, " (initial gains)"}, std::pair{&r.after, " (tuned)"}}) {
      for (std::string& w : loop::EnvelopeWarnings(EnvelopeLog(spec, *response), rig, r.scenario->name + which)) {
        PrintWarning("tune", w);
        envelope.push_back(std::move(w));
      }
    }
  }
  summary["envelope_warnings"] = envelope;
  if (!envelope.empty()) {
    std::string text;
    for (const std::string& w : envelope) text += (text.empty() ? "- " : "\n- ") + w;
    report.Heading(2, "Warning: the tuned loop leaves the rig's envelope").Paragraph(text);
  }
  const TuningScenario& first = *runs.front().scenario;
  summary["simulation"] = {{"dt_s", first.dt},
                           {"sample_time_s", first.sample_time},
                           {"steps_per_simulation", static_cast<long long>(std::llround(first.duration / first.dt))},
                           {"integrator", "RK4, fixed step"}};
  summary["worst_case_ise"] = {{"before_(" + unit + ")^2.s", worst_before},
                               {"after_(" + unit + ")^2.s", worst_after},
                               {"scenario_after", runs[worst].scenario->name}};
  report.Heading(2, "Scenarios before and after tuning (5.83)-(5.87)")
      .Table({"scenario", "ISE before [(" + unit + ")^2.s]", "ISE after", "IAE before [" + unit + ".s]", "IAE after",
              "RMS effort before [N.m]", "RMS effort after"},
             rows);
  if (runs.size() > 1) {
    report.Paragraph("Worst case: the largest ISE after tuning is " + FormatNumber(worst_after, 4) + " (" + unit +
                     ")^2.s, in scenario " + runs[worst].scenario->name + "; before tuning the largest was " +
                     FormatNumber(worst_before, 4) + " (" + unit + ")^2.s.");
    // The whole envelope at a glance: the response figures below show a few scenarios, the table
    // every one as digits; here every scenario's ISE before and after (CategoryFigure: a log axis
    // where they span a decade, as a robust tune's do between an empty hook and 300 pipes).
    std::vector<std::string> names;
    std::vector<double> before, after;
    for (const BeforeAfter& r : runs) {
      names.push_back(r.scenario->name);
      before.push_back(r.before.performance.ise);
      after.push_back(r.after.performance.ise);
    }
    const PlotSpec overview = CategoryFigure(
        "ISE of every scenario before and after tuning (" + spec.setup.controller.label + ")", "scenario",
        "ISE [(" + unit + ")^2.s]", names,
        {{"before (initial gains)", before, kBeforeColour, PlotMarker::kCircle}, {"after (tuned gains)", after, kAfterColour}});
    report.Image(overview.title, dir.Plot(overview, "ise_by_scenario"));
  }

  // Plots: the first few scenarios and the worst one after tuning.
  std::vector<size_t> plotted;
  for (size_t i = 0; i < runs.size() && static_cast<int>(i) < max_plots; ++i) plotted.push_back(i);
  if (std::find(plotted.begin(), plotted.end(), worst) == plotted.end()) plotted.push_back(worst);
  const bool vertical = spec.setup.kind == LoopKind::kVertical;
  // Field engineers read hook speed in ft/min and rotary speed in rpm; the CSV stays SI.
  const double to_display = vertical ? 60.0 / 0.3048 : 1.0 / units::kRpm;
  const std::string display = vertical ? "ft/min" : "rpm";
  if (dir.plot_formats() != PlotFormats::kNone) report.Heading(2, "Responses");
  for (size_t i : plotted) {
    const BeforeAfter& r = runs[i];
    auto scaled = [&](const std::vector<double>& v) {
      std::vector<double> out(v);
      for (double& x : out) x *= to_display;
      return out;
    };
    PlotSpec ps;
    ps.title = "Scenario " + r.scenario->name + ": " + (vertical ? "hook speed" : "top-drive speed") +
               " before and after tuning (" + spec.setup.controller.label + ")";
    ps.x_label = "time [s]";
    ps.y_label = (vertical ? "hook speed [" : "top-drive speed [") + display + "]";
    PlotSeries ref{r.scenario->channels.Has(solvers::kTargetChannel) ? "target" : "reference", r.after.t, scaled(r.after.reference)};
    ref.dashed = true;
    ps.series.push_back(ref);
    ps.series.push_back(Pinned({"before (initial gains)", r.before.t, scaled(r.before.measurement)}, kBeforeColour));
    ps.series.push_back(Pinned({"after (tuned gains)", r.after.t, scaled(r.after.measurement)}, kAfterColour));
    if (spec.requirements.enabled && !r.after.t.empty()) {
      // The requirements (10.4.3) as bounds on the tuned response, as Simulink Design Optimization
      // draws step bounds: the overshoot bound from the step, the settling band from the settling
      // time, and 90 % of the step reached within rise_time of the response's own 10 % crossing
      // (the rise is t90 - t10, so a bound from the step time would misdraw a response with a dead
      // time). The figure showed the response alone.
      const RequirementSpec& q = spec.requirements;
      const double r0 = r.after.reference.front() * to_display, r1 = r.after.reference.back() * to_display;
      const double t_end = r.after.t.back(), step = r1 - r0;
      const auto bound = [&](const std::string& label, double from, double level, PlotColour colour) {
        AddBound(ps, label, from, t_end, r0 + level * step, colour, PlotAxis::kY1);
      };
      if (std::isfinite(q.overshoot)) {
        bound("overshoot bound (+" + FormatNumber(100.0 * q.overshoot, 3) + " %)", q.step_time, 1.0 + q.overshoot, PlotColour::kBlack);
      }
      if (std::isfinite(q.rise_time) && step != 0.0) {
        for (size_t k = 0; k < r.after.t.size(); ++k) {
          if (r.after.t[k] >= q.step_time && (r.after.measurement[k] * to_display - r0) / step >= 0.1) {
            bound("90 % of the step within the rise time of its 10 % (tuned)", r.after.t[k] + q.rise_time, 0.9,
                  PlotColour::kGrey);
            break;
          }
        }
      }
      if (std::isfinite(q.settling_time)) {
        const std::string band = " (settling, +/-" + FormatNumber(100.0 * q.band, 3) + " %)";
        bound("band" + band, q.step_time + q.settling_time, 1.0 + q.band, PlotColour::kPurple);
        bound("", q.step_time + q.settling_time, 1.0 - q.band, PlotColour::kPurple);
      }
    }
    const double r0 = r.after.reference.empty() ? 0.0 : r.after.reference.front() * to_display;
    const double r1 = r.after.reference.empty() ? 0.0 : r.after.reference.back() * to_display;
    if (spec.requirements.enabled && r1 != r0) {
      // Whether the requirements hold is read within a few per cent of the final value, which at
      // the response's scale is a line's width (the 1 % overshoot bound, the 2 % band and the curve
      // lay within 0.16 ft/min of -8 on a 16 ft/min axis): the tuned response's distance from the
      // reference's final value in per cent of the step, from its 90 % crossing on, with the bounds.
      const RequirementSpec& q = spec.requirements;
      const double step = r1 - r0;
      PlotSeries deviation{"tuned - the reference's final value, from its 90 % crossing", {}, {}};
      deviation.colour = kAfterColour;
      for (size_t k = 0; k < r.after.t.size(); ++k) {
        const double y = r.after.measurement[k] * to_display;
        if (deviation.x.empty() && !(r.after.t[k] >= q.step_time && (y - r0) / step >= 0.9)) continue;
        deviation.x.push_back(r.after.t[k]);
        deviation.y.push_back(100.0 * (y - r1) / step);
      }
      if (!deviation.x.empty()) {
        const double t_end = r.after.t.back();
        deviation.axis = PlotAxis::kLower;
        ps.series.push_back(std::move(deviation));
        const auto lower_bound = [&](const std::string& label, double from, double level, PlotColour colour) {
          AddBound(ps, label, from, t_end, level, colour, PlotAxis::kLower);
        };
        if (std::isfinite(q.overshoot)) lower_bound("", q.step_time, 100.0 * q.overshoot, PlotColour::kBlack);
        if (std::isfinite(q.settling_time)) {
          lower_bound("", q.step_time + q.settling_time, 100.0 * q.band, PlotColour::kPurple);
          lower_bound("", q.step_time + q.settling_time, -100.0 * q.band, PlotColour::kPurple);
        }
        ps.lower_label = "tuned - target [% of the step]";
      }
    } else {
      // At the scale of the response the three lines merge: the change tuning made goes in a panel of its own.
      const size_t common = std::min(r.before.measurement.size(), r.after.measurement.size());
      std::vector<double> change(common);
      for (size_t k = 0; k < common; ++k) change[k] = (r.after.measurement[k] - r.before.measurement[k]) * to_display;
      PlotSeries change_series{"after - before", std::vector<double>(r.after.t.begin(), r.after.t.begin() + common),
                               change};
      change_series.axis = PlotAxis::kLower;
      ps.series.push_back(change_series);
      ps.lower_label = "after - before [" + display + "]";
    }
    const std::string base = "response_" + r.scenario->name;
    report.Image(ps.title, dir.Plot(ps, base));
    // A well-tuned loop lies on its reference at the scale of the response: the error shows the change.
    auto error = [&](const TuningResponse& x) {
      std::vector<double> e(x.t.size());
      for (size_t k = 0; k < e.size(); ++k) e[k] = (x.reference[k] - x.measurement[k]) * to_display;
      return e;
    };
    PlotSpec es;
    es.title = "Scenario " + r.scenario->name + ": tracking error before and after tuning (" +
               spec.setup.controller.label + ")";
    es.x_label = "time [s]";
    es.y_label = "error " + std::string(r.scenario->channels.Has(solvers::kTargetChannel) ? "target" : "reference") + " - measurement [" +
                 display + "]";
    es.series.push_back(Pinned({"before (initial gains)", r.before.t, error(r.before)}, kBeforeColour));
    PlotSeries after_error = Pinned({"after (tuned gains)", r.after.t, error(r.after)}, kAfterColour);
    after_error.dashed = true;  // drawn over "before": dashed, so that where they coincide both show
    es.series.push_back(after_error);
    const std::string ebase = "error_" + r.scenario->name;
    report.Image(es.title, dir.Plot(es, ebase));
    // A zoom on the largest error before tuning (a twentieth of the scenario around it): at the
    // scale of the whole run the transients are spikes, and there the change shows.
    const std::vector<double> eb = error(r.before);
    size_t peak = 0;
    for (size_t k = 0; k < eb.size(); ++k) {
      if (std::abs(eb[k]) > std::abs(eb[peak])) peak = k;
    }
    if (!eb.empty() && eb[peak] != 0.0) {
      const double w = r.scenario->duration / 20.0, from = r.before.t[peak] - 0.2 * w, to = r.before.t[peak] + 0.8 * w;
      PlotSpec zs = es;
      zs.title = "Scenario " + r.scenario->name + ": the tracking error around its largest value, before and after";
      for (PlotSeries& z : zs.series) {
        PlotSeries cut = z;
        cut.x.clear(), cut.y.clear();
        for (size_t k = 0; k < z.x.size(); ++k) {
          if (z.x[k] >= from && z.x[k] <= to) cut.x.push_back(z.x[k]), cut.y.push_back(z.y[k]);
        }
        z = std::move(cut);
      }
      report.Image(zs.title, dir.Plot(zs, "error_zoom_" + r.scenario->name));
    }
  }
  summary["plots"] = dir.plot_files();

  // Written while the figures render (the CSVs of a long scenario are megabytes).
  for (const BeforeAfter& r : runs) {
    WriteCsv(dir.PathFor("responses_" + r.scenario->name + ".csv"), {{"time", "s", r.after.t},
                                                                     {"reference", unit, r.after.reference},
                                                                     {"measurement_before", unit, r.before.measurement},
                                                                     {"measurement_after", unit, r.after.measurement},
                                                                     {"command_before", "N.m", r.before.command},
                                                                     {"command_after", "N.m", r.after.command}});
  }
}

std::string TunedToml(const TuneSpec& spec, const std::vector<std::string>& gain_set_names,
                      const std::vector<std::vector<double>>& values) {
  std::ostringstream os;
  os << "# Tuned by `derrick tune` (job '" << spec.name << "'). Paste into a simulate job.\n";
  const char* section = spec.setup.kind == LoopKind::kVertical ? "controller.drawworks" : "controller.top_drive";
  os << "[" << section << "]\n";
  os << "type = \"" << spec.setup.controller.type << "\"\n";
  if (!spec.setup.controller.preset.empty()) os << "preset = \"" << spec.setup.controller.preset << "\"\n";
  // The job's own fixed keys stay as they were, so the pasted section builds the same controller.
  for (const auto& [k, v] : spec.setup.controller.numbers) {
    if (std::find(spec.setup.tuned.begin(), spec.setup.tuned.end(), k) == spec.setup.tuned.end()) {
      os << k << " = " << FormatNumber(v, 17) << "\n";
    }
  }
  for (const auto& [k, v] : spec.setup.controller.strings) os << k << " = \"" << v << "\"\n";
  if (values.size() == 1) {
    for (size_t i = 0; i < spec.setup.tuned.size(); ++i) {
      os << spec.setup.tuned[i] << " = " << FormatNumber(values[0][i], 17) << "\n";
    }
    return os.str();
  }
  // A gain schedule: one value per operating point, which simulate interpolates at its rig's pipe
  // count (job/controller_spec.h), exact at each point.
  auto list = [&](auto value_at) {
    std::string out = "[";
    for (size_t g = 0; g < values.size(); ++g) out += (g ? ", " : "") + FormatNumber(value_at(g), 17);
    return out + "]";
  };
  os << "\n# The gain schedule of operating points " << gain_set_names.front() << " ... " << gain_set_names.back()
     << ", interpolated linearly in the rig's pipes.\n";
  os << "[" << section << ".schedule]\n";
  os << "pipes = " << list([&](size_t g) { return spec.schedule_pipes[g]; }) << "\n";
  for (size_t i = 0; i < spec.setup.tuned.size(); ++i) {
    os << spec.setup.tuned[i] << " = " << list([&](size_t g) { return values[g][i]; }) << "\n";
  }
  return os.str();
}

nlohmann::json ParametersJson(const std::vector<solvers::BoundedParameter>& parameters, const std::vector<double>& values) {
  nlohmann::json rows = nlohmann::json::array();
  for (size_t i = 0; i < parameters.size(); ++i) {
    const auto& p = parameters[i];
    const double tol = 1e-9 * std::max(1.0, std::abs(p.upper - p.lower));
    rows.push_back({{"name", p.name},
                    {"initial", p.initial},
                    {"final", values[i]},
                    {"lower", p.lower},
                    {"upper", p.upper},
                    {"scale", p.scale},
                    {"at_bound", std::abs(values[i] - p.lower) <= tol || std::abs(values[i] - p.upper) <= tol}});
  }
  return rows;
}

}  // namespace derrick::app
