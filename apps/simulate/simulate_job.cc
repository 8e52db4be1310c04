#include "simulate/simulate_job.h"

#include "job/headline.h"
#include "job/resource_estimate.h"
#include "derrick/loop/envelope_check.h"

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "derrick/input_error.h"
#include "derrick/model/drilling_plant.h"
#include "derrick/units/units.h"
#include "derrick/loop/case_loop.h"
#include "derrick/loop/run_case.h"
#include "job/signal_spec.h"
#include "job/fault_spec.h"
#include "simulate/greybox_plant_job.h"
#include "simulate/identified_model_job.h"
#include "simulate/simulate_figures.h"
#include "simulate/stop_report.h"
#include "job/simulate_spec.h"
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
using loop::CaseResult;
using loop::EnvelopeWarnings;
using loop::RunOneCase;
using loop::StickSlipStats;
using loop::kChannels;

namespace {

nlohmann::json PerformanceJson(const metrics::Performance& m, const std::string& e_unit) {
  nlohmann::json j;
  j["ise"] = m.ise;
  j["iae"] = m.iae;
  j["itae"] = m.itae;
  j["rmse"] = m.rmse;
  j["rms_effort"] = m.rms_effort;
  j["window_s"] = m.duration;
  j["units"] = {{"ise", "(" + e_unit + ")^2.s"}, {"iae", e_unit + ".s"}, {"itae", e_unit + ".s^2"},
                {"rmse", e_unit}, {"rms_effort", "N.m"}};
  return j;
}

nlohmann::json StickSlipJson(const StickSlipStats& s) {
  nlohmann::json j;
  j["stick_time_s"] = s.stick_s;
  j["stick_slip_transient_time_s"] = s.transient_s;
  j["slip_time_s"] = s.slip_s;
  j["stick_events"] = s.stick_events;
  j["first_stick_s"] = std::isnan(s.first_stick_s) ? nlohmann::json() : nlohmann::json(s.first_stick_s);
  j["max_bit_speed_rpm"] = s.max_bit_speed / units::kRpm;
  j["min_bit_speed_rpm"] = s.min_bit_speed / units::kRpm;
  j["mean_bit_speed_rpm"] = s.mean_bit_speed / units::kRpm;
  j["reference_rpm"] = s.reference / units::kRpm;
  if (s.reference != 0) j["max_bit_speed_over_reference"] = s.max_bit_speed / s.reference;
  j["severity_index"] = s.severity;
  j["severity_index_definition"] = "(max - min)/(2 mean) of the bit speed over the analysis window";
  return j;
}

std::vector<PlotRequest> DefaultPlots(const SimulateSpec& s) {
  std::vector<PlotRequest> plots;
  if (s.plant != "hoist" && s.plant != "identified") {
    std::vector<std::string> speeds = {"top_drive_speed", "bit_speed"};
    if (s.scenario.Has("rotary_speed_reference")) speeds.insert(speeds.begin(), "rotary_speed_reference");
    plots.push_back({"rotary_speeds", "Rotational speeds", speeds, "rpm", false});
    plots.push_back({"bit_speed_cases", "Bit speed", {"bit_speed"}, "rpm", true});
  }
  if (s.plant != "torsional") {
    std::vector<std::string> v = {"hook_speed"};
    if (s.scenario.Has("hook_speed_reference")) v.insert(v.begin(), "hook_speed_reference");
    plots.push_back({"hook_speed", "Hook speed", v, "ft/min", false});
    plots.push_back({"hook_position", "Hook position", {"hook_position"}, "m", false});
  }
  return plots;
}

}  // namespace


int RunSimulateJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  if (IsGreyBoxPlantJob(job)) return RunGreyBoxPlantJob(job, options, summary_out);
  if (IsIdentifiedPlantJob(job)) return RunIdentifiedModelJob(job, options, summary_out);
  const SimulateSpec spec = ReadSimulateSpec(job.root());
  const ResourceLimits limits = ReadResourceLimits(job.root(), options);
  job.CheckAllKeysUsed();
  std::vector<PlotRequest> plots = spec.plots.empty() ? DefaultPlots(spec) : spec.plots;
  const std::vector<CaseSpec> case_specs = EnumerateCases(spec);
  const ResourceEstimate estimate = EstimateSimulateResources(spec, case_specs, job.root());
  CheckResources(estimate, limits, job.path().string());

  // The output folder is checked before the run (a bad --out fails fast) and filled only at the end.
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / spec.name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);

  std::vector<CaseResult> results;
  ProgressPrinter progress("simulate " + spec.name, ProgressOptions{options.quiet});
  for (const CaseSpec& c : case_specs) {
    progress.Fraction(static_cast<long>(results.size()), static_cast<long>(case_specs.size()), "case " + c.label);
    try {
      results.push_back(RunOneCase(spec, c));
    } catch (const DivergenceError& e) {
      // One write: a sweep's cases fail side by side on threads.
      std::cerr << ("derrick simulate: job '" + spec.name + "' failed (" + c.label + "): " + e.what() + "\n");
      return kExitJobFailed;
    }
  }
  // Check every plot against the logged signals before anything is written. A signal may be absent
  // from some cases (section2_speed exists only with 4 or more sections), but not from all.
  for (const PlotRequest& p : plots) {
    for (const std::string& sig : p.signals) {
      bool found = false;
      for (const CaseResult& r : results) found = found || r.log.Find(sig) >= 0;
      if (!found) results.front().log.Column(sig);  // throws InputError listing the logged signals
    }
  }

  // Plots: per case, or one overlay across cases. Started first, so that gnuplot renders while the
  // CSVs are written; linked in the report further down.
  std::vector<std::pair<std::string, PlotFiles>> figures;
  for (const PlotRequest& p : plots) {
    for (SimulateFigure& f : SimulateFigures(spec, p, results)) figures.emplace_back(f.spec.title, dir.Plot(f.spec, f.base));
  }
  // The emergency stops' numbers and figures, per case that stopped.
  std::vector<std::optional<loop::StopAnalysis>> stops;
  for (const CaseResult& r : results) {
    stops.push_back(AnalyseCaseStop(spec, r));
    if (!stops.back()) continue;
    for (SimulateFigure& f : StopFigures(spec, r, *stops.back())) figures.emplace_back(f.spec.title, dir.Plot(f.spec, f.base));
  }

  nlohmann::json summary = NewJobSummary(spec.name, "simulate", job);
  summary["description"] = spec.description;
  summary["resources"] = ResourceJson(estimate, limits);
  summary["rig"] = {{"preset", spec.rig.params.name},
                    {"pipes", spec.rig.pipes},
                    {"convention", ConventionName(spec.rig.convention)},
                    {"inertia_split", spec.rig.split == model::InertiaSplit::kEqual ? "equal" : "thirds"}};
  summary["plant"] = spec.plant;
  if (spec.plant == "identified" && spec.identified_sampled) {
    summary["identified_model"] = {{"model", spec.identified_name},
                                   {"sample_time_s", spec.identified_sample_time},
                                   {"form", "discrete, run at its sample time: the drawworks torque command [N.m] "
                                            "sampled and held, the hook speed [m/s] held between the samples"}};
  } else if (spec.plant == "identified") {
    summary["identified_model"] = {{"model", spec.identified_name},
                                   {"numerator", spec.identified_numerator},
                                   {"denominator", spec.identified_denominator},
                                   {"form", "N(s)/D(s) from the drawworks torque command [N.m] to the hook speed [m/s]"}};
  }
  summary["simulation"] = {{"dt_s", spec.clock.dt},
                           {"duration_s", spec.clock.duration},
                           {"sample_time_s", spec.clock.dt * spec.clock.control_every},
                           {"log_interval_s", spec.clock.dt * spec.clock.log_every},
                           {"steps", spec.clock.steps},
                           {"integrator", spec.identified_sampled
                                              ? "the identified model's own recursion at its sample time, the hook position integrated exactly"
                                              : "RK4, fixed step"}};
  ReportBuilder report;
  report.Heading(1, "simulate: " + spec.name);
  if (!spec.description.empty()) report.Paragraph(spec.description);
  if (spec.plant == "identified") {
    report.Paragraph("Plant: the identified model " + spec.identified_name +
                     (spec.identified_sampled ? " (discrete, at its sample time " + FormatNumber(spec.identified_sample_time, 6) +
                                                    " s: the torque sampled and held, the speed held between samples)"
                                              : " (its continuous form)") +
                     ", from the drawworks torque command to the hook speed, in deviations from "
                     "the operating point it was identified around; no gravity compensation is added.");
  }
  report.KeyValue({{"rig", spec.rig.params.name + ", " + FormatNumber(spec.rig.pipes, 6) + " pipes, " +
                               ConventionName(spec.rig.convention) + " C/K convention"},
                   {"plant", spec.plant},
                   {"dt", FormatNumber(spec.clock.dt, 6) + " s, " + std::to_string(spec.clock.steps) + (spec.identified_sampled ? " steps" : " RK4 steps")}});

  // Outside the rig's envelope: said on stderr, in the summary and at the top of the report.
  std::vector<std::string> envelope;
  std::vector<bool> outside_envelope;
  for (size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    // The commands count until a stop takes the torque away (a soft trip or Cat 2 leaves the loop in control).
    const double stop_at = stops[i] && std::isfinite(stops[i]->torque_off_time) ? stops[i]->torque_off_time
                                                                                : std::numeric_limits<double>::infinity();
    std::vector<std::string> own = EnvelopeWarnings(r.log, spec.rig.params, r.label, stop_at);
    outside_envelope.push_back(!own.empty());
    for (std::string& w : own) envelope.push_back(std::move(w));
    if (stops[i]) {
      for (std::string& w : StopWarnings(*stops[i], r.label)) envelope.push_back(std::move(w));
    }
  }
  summary["envelope_warnings"] = envelope;
  for (SimulateFigure& f : CaseMeasureFigures(results, outside_envelope)) figures.emplace_back(f.spec.title, dir.Plot(f.spec, f.base));
  if (!envelope.empty()) {
    std::string text = "The run left the rig's physical envelope:";
    for (const std::string& w : envelope) {
      PrintWarning("simulate", w);
      text += "\n- " + w;
    }
    report.Heading(2, "Warning: outside the rig's envelope").Paragraph(text);
  }

  std::vector<std::vector<std::string>> rows;
  nlohmann::json cases = nlohmann::json::array();
  std::vector<std::vector<std::string>> stop_rows;
  for (size_t i = 0; i < results.size(); ++i) {
    const CaseResult& r = results[i];
    nlohmann::json c;
    if (spec.faults.enabled) {
      c["emergency_stop"] = stops[i] ? StopJson(*stops[i]) : nlohmann::json();
      if (stops[i]) stop_rows.push_back(StopRow(*stops[i], r.label));
    }
    c["label"] = r.label;
    if (spec.plant != "hoist" && spec.plant != "identified") c["sections"] = r.sections, c["states"] = 2 * r.sections + (spec.plant == "drilling" ? 6 : 2);
    if (!r.top_drive_controller.empty()) c["top_drive_controller"] = r.top_drive_controller;
    if (!r.drawworks_controller.empty()) c["drawworks_controller"] = r.drawworks_controller;
    c["wall_time_s"] = r.wall_s;
    c["steps_per_second"] = r.wall_s > 0 ? r.steps / r.wall_s : 0.0;
    if (r.has_rotary) c["rotary_loop"] = PerformanceJson(r.rotary, "rad/s");
    if (r.has_hoist) c["hoist_loop"] = PerformanceJson(r.hoist, "m/s");
    if (r.has_string) c["stick_slip"] = StickSlipJson(r.stick_slip);
    nlohmann::json sw = nlohmann::json::array();
    for (double t : r.switch_times) sw.push_back(std::isnan(t) ? nlohmann::json() : nlohmann::json(t));
    if (!sw.empty()) c["switch_times_s"] = sw;
    if (r.has_supervision) {
      nlohmann::json& transitions = c["transitions"] = nlohmann::json::array();
      for (const supervisor::TransitionRecord& e : r.transitions) {
        transitions.push_back(
            {{"machine", e.machine}, {"time_s", e.time_s}, {"from", e.from}, {"to", e.to}, {"cause", e.cause}});
      }
    }
    nlohmann::json final_values;
    for (size_t i = 0; i < r.log.columns(); ++i) {
      final_values[r.log.name(i) + " [" + r.log.unit(i) + "]"] = r.log.column(i).back();
    }
    c["final_values"] = final_values;
    const std::string csv = "timeseries" + r.file_suffix + ".csv";
    std::vector<Column> columns{{"time", "s", r.log.time()}};
    for (size_t i = 0; i < r.log.columns(); ++i) columns.push_back({r.log.name(i), r.log.unit(i), r.log.column(i)});
    WriteCsv(dir.PathFor(csv), columns);
    c["timeseries_csv"] = csv;
    cases.push_back(c);

    std::vector<std::string> row = {r.label, FormatNumber(r.wall_s, 3)};
    if (r.has_string) {
      row.push_back(FormatNumber(r.stick_slip.stick_s, 4));
      row.push_back(FormatNumber(r.stick_slip.slip_s, 4));
      row.push_back(FormatNumber(r.stick_slip.max_bit_speed / units::kRpm, 4));
    }
    rows.push_back(row);
  }
  summary["cases"] = cases;
  // Design margins of the linear designs (LSC, 5.1.3), at the first case's section count.
  nlohmann::json designs = nlohmann::json::array();
  auto design = [&](const std::vector<ControllerSpec>& specs, LoopKind kind, double rig_max) {
    for (const ControllerSpec& c : specs) {
      const double max = c.torque_max > 0 ? c.torque_max : rig_max;
      nlohmann::json d = DesignReport(c, LoopContext{kind, spec.clock.dt * spec.clock.control_every, max, &spec.rig,
                                                      case_specs.front().sections});
      if (!d.is_null()) designs.push_back(d);
    }
  };
  design(spec.drawworks, LoopKind::kVertical, spec.rig.params.drawworks_torque_max);
  design(spec.top_drive, LoopKind::kRotational, spec.rig.params.top_drive_torque_max);
  if (!designs.empty()) {
    summary["design_margins"] = designs;
    std::vector<std::vector<std::string>> t;
    for (const auto& d : designs) {
      auto cell = [](const nlohmann::json& v) { return v.is_number() ? FormatNumber(v.get<double>(), 4) : v.get<std::string>(); };
      t.push_back({d["controller"].get<std::string>() + " (" + d["loop"].get<std::string>() + ")",
                   cell(d["continuous"]["gain_margin_db"]), cell(d["continuous"]["phase_margin_deg"]),
                   cell(d["continuous"]["gain_crossover_rad_per_s"]), cell(d["sampled"]["gain_margin_db"]),
                   cell(d["sampled"]["phase_margin_deg"])});
    }
    report.Heading(2, "Loop-shaping design margins (5.1.3)")
        .Table({"controller", "GM [dB]", "PM [deg]", "crossover [rad/s]", "sampled GM [dB]", "sampled PM [deg]"}, t);
  }

  std::vector<std::string> headers = {"case", "wall time [s]"};
  if (results.front().has_string) {
    headers.insert(headers.end(), {"stick [s]", "slip [s]", "max bit speed [rpm]"});
  }
  report.Heading(2, "Cases").Table(headers, rows);
  // The layout of Tables 9.1–9.3: one row per case, the measures (5.83)–(5.87) of each closed loop.
  auto loop_table = [&](const char* title, bool CaseResult::*has, metrics::Performance CaseResult::*m,
                        const std::string& e_unit) {
    if (!(results.front().*has)) return;
    std::vector<std::vector<std::string>> t;
    for (const CaseResult& r : results) {
      const metrics::Performance& q = r.*m;
      t.push_back({r.label, FormatNumber(q.ise, 5), FormatNumber(q.iae, 5), FormatNumber(q.itae, 5),
                   FormatNumber(q.rmse, 5), FormatNumber(q.rms_effort, 5)});
    }
    report.Heading(2, title).Table({"case", "ISE [(" + e_unit + ")^2.s]", "IAE [" + e_unit + ".s]",
                                    "ITAE [" + e_unit + ".s^2]", "RMSE [" + e_unit + "]", "RMS effort [N.m]"},
                                   t);
  };
  loop_table("Vertical loop: hook speed error (5.83)-(5.87)", &CaseResult::has_hoist, &CaseResult::hoist, "m/s");
  loop_table("Rotational loop: top-drive speed error (5.83)-(5.87)", &CaseResult::has_rotary, &CaseResult::rotary,
             "rad/s");

  if (spec.faults.enabled) {
    report.Heading(2, "Emergency stops (6.4)");
    if (stop_rows.empty()) {
      report.Paragraph("No case stopped: the emergency-stop chart stayed normal.");
    } else {
      report.Paragraph("From the trigger to rest (|v| <= " + FormatNumber(spec.faults.stops.standstill_speed, 3) +
                       " m/s to the end of the run); the distance to the travel limit the hook was heading for "
                       "(TTL or DTL) is what the stop may use.");
      report.Table(StopRowHeaders(), stop_rows);
    }
  }
  // The supervisor's transitions, with their causes: the stations, limits and operator actions a
  // run went through (the first 60 per case; summary.json has them all).
  for (const CaseResult& r : results) {
    if (!r.has_supervision || r.transitions.empty()) continue;
    std::vector<supervisor::TransitionRecord> by_time = r.transitions;  // each machine lists its own; merge by time
    std::stable_sort(by_time.begin(), by_time.end(), [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
    std::vector<std::vector<std::string>> trows;
    for (size_t k = 0; k < by_time.size() && k < 60; ++k) {
      const supervisor::TransitionRecord& e = by_time[k];
      trows.push_back({FormatNumber(e.time_s, 6), e.machine, e.from + " -> " + e.to, e.cause});
    }
    report.Heading(2, "Supervisor transitions" + (results.size() > 1 ? " (" + r.label + ")" : "") + ": " +
                          std::to_string(r.transitions.size()))
        .Table({"time [s]", "machine", "transition", "cause"}, trows);
  }
  if (options.plots != PlotFormats::kNone) report.Heading(2, "Plots");
  for (const auto& [title, files] : figures) report.Image(title, files);
  summary["plots"] = dir.plot_files();
  if (!spec.reference_notes.empty()) {
    report.Heading(2, "Notes");
    for (const std::string& n : spec.reference_notes) report.Paragraph(n);
  }
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick simulate: " << spec.name << " -> " << out.string() << "\n" << SimulateHeadline(summary);
  }
  if (summary_out) *summary_out = summary;
  return kExitOk;
}

std::string SimulateHelp() {
  std::ostringstream os;
  os << "derrick simulate JOB.toml [--out DIR] [--quiet] [--plots png|svg|all|none]\n\n"
        "Simulates a plant of thesis chapter 3 with fixed-step RK4 and writes summary.json, timeseries CSV,\n"
        "plots (PNG by default, see --plots) and report.md to DIR (default out/<name>/). Job-file keys:\n\n"
        "name = \"...\"   (required; names the output folder)   description = \"...\"   notes = [\"...\"]\n"
     << RigHelp()
     << "[plant]\n"
        "  type = \"torsional\" | \"hoist\" | \"drilling\"   torsional: top drive + string + bit, hook speed prescribed;\n"
        "                                   hoist: drawworks + drum + hook; drilling: both, coupled at the bit\n"
        "  sections = 2 or [2, 3, 4]          lumped sections n + 1 (3.43); a list runs one case each\n"
        "  ideal_actuators = false            bypass the (3.1) actuator dynamics (saturation stays)\n"
        "  cutting_torque = false             add the cutting torque (3.34) to the bit load\n"
        "  bit_force_model = \"cutting\" | \"cutting_and_friction\"   (3.33) or (3.24)-(3.26)\n"
        "  absorber = false, absorber_reaction_on_top = false      shock sub (5.80)-(5.82)\n"
        "  initial_hook_position = 0 (m), initial_rotary_speed = 0 (rad/s)\n"
        "[simulation]\n"
        "  dt (s, required), duration (s, required), sample_time = 1e-3 (s, multiple of dt),\n"
        "  log_interval = 1e-3 (s, multiple of dt), state_bound = 1e12 (divergence bound on |state|)\n"
        "[scenario]   channels (each a signal, see below):\n";
  for (const auto& c : kChannels) os << "  " << c.name << " [" << c.unit << "]  " << c.meaning << "\n";
  os << "  [[scenario.switch]] channel = \"hook_speed\", watch = \"bit_speed\", above = \"3 rpm\" (or below),\n"
        "                      then = <signal>   latched replacement of a channel's signal (9.1.2)\n"
        "[controller.top_drive] / [controller.drawworks]   one controller per loop:\n"
     << ControllerHelp()
     << "[[compare.top_drive]] / [[compare.drawworks]]   the same keys; one case per entry, compared in one table;\n"
        "                          with both, entries pair up by index (one controller type on both loops);\n"
        "                          a compared list replaces that loop's [controller.*] table; cases and their\n"
        "                          files are named by the labels (unlabelled entries of one type: \"PI 1\", \"PI 2\")\n"
        "[compare] shaping_wn = [1, 2, 5]      one case per [supervisor] shaping wn (10.6.3)\n"
        "[plant] wob_manipulation_p = 0        > 0: WOB manipulation (5.76)-(5.79) with this P sets the hook speed\n"
        "[output] states = false              also log every plant state (names as in the CSV header)\n"
     << SupervisionHelp()
     << FaultsHelp()
     << "[[output.plot]] file, title, signals = [...], unit = \"rpm\" (display unit), overlay_cases = false\n"
     << "  with two or more cases the job also draws ise_by_case_hook.png / ise_by_case_top_drive.png: every\n"
     << "  case's ISE (5.83) on one axis per closed loop (no plot may use those names)\n"
        "[analysis] from = 0 (s): start of the window for the stick-slip statistics\n\n"
     << IdentifiedPlantHelp() << "\n"
     << GreyBoxPlantHelp() << "\n"
     << SignalHelp() << "\n";
  return os.str();
}

}  // namespace derrick::app
