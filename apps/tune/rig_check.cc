#include "tune/rig_check.h"

#include "derrick/input_error.h"
#include "support/number_format.h"
#include "support/plot.h"
#include "support/warning.h"

namespace derrick::app {

void WriteRigCheck(const TuneSpec& spec, const std::vector<BeforeAfter>& runs, const std::vector<double>& tuned,
                   OutputDirectory& dir, nlohmann::json& summary, ReportBuilder& report) {
  if (!spec.setup.identified() || !spec.check_on_rig) return;
  TuningLoopSetup rig = spec.setup;
  rig.UseRigModel();
  // The identified model works in deviations from the holding torque; on the rig that torque is
  // the gravity compensation (3.19).
  rig.controller.feedforward = true;
  const std::string unit = SpeedUnit(spec.setup.kind);
  const double to_display = 60.0 / 0.3048;  // ft/min, as the other hook-speed figures
  nlohmann::json rows_json = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  std::vector<std::pair<std::string, PlotFiles>> figures;
  for (const BeforeAfter& r : runs) {
    // The gains are the identified model's optimum; on the rig they may leave its envelope. That
    // is the check's finding, reported with the rest (it ended the whole job with exit 1, no place
    // and the tuned gains lost).
    TuningResponse on_rig;
    try {
      on_rig = SimulateTuningResponse(rig, *r.scenario, tuned);
    } catch (const DivergenceError& e) {
      const std::string what = std::string("the tuned gains on the rig model: ") + e.what();
      PrintWarning("tune", "check_on_rig, scenario '" + r.scenario->name + "': " + what);
      rows_json.push_back({{"scenario", r.scenario->name},
                           {"identified", MetricsJson(r.after.performance, unit)},
                           {"rig", {{"diverged", what}, {"time_s", e.time()}, {"signal", e.signal()}}}});
      rows.push_back({r.scenario->name, FormatNumber(r.after.performance.ise, 5), "diverged at " + FormatNumber(e.time(), 4) + " s",
                      FormatNumber(r.after.performance.iae, 5), "-", FormatNumber(r.after.performance.rms_effort, 5), "-"});
      continue;
    }
    rows_json.push_back({{"scenario", r.scenario->name},
                         {"identified", MetricsJson(r.after.performance, unit)},
                         {"rig", MetricsJson(on_rig.performance, unit)}});
    rows.push_back({r.scenario->name, FormatNumber(r.after.performance.ise, 5), FormatNumber(on_rig.performance.ise, 5),
                    FormatNumber(r.after.performance.iae, 5), FormatNumber(on_rig.performance.iae, 5),
                    FormatNumber(r.after.performance.rms_effort, 5), FormatNumber(on_rig.performance.rms_effort, 5)});
    auto scaled = [&](const std::vector<double>& v) {
      std::vector<double> out(v);
      for (double& x : out) x *= to_display;
      return out;
    };
    PlotSpec ps;
    ps.title = "Scenario " + r.scenario->name + ": the gains tuned on the identified model, on it and on the rig model";
    ps.x_label = "time [s]";
    ps.y_label = "hook speed [ft/min]";
    ps.y2_label = "rig - identified [ft/min]";
    PlotSeries ref{"reference", r.after.t, scaled(r.after.reference)};
    ref.dashed = true;
    ps.series.push_back(ref);
    ps.series.push_back({"on the identified model", r.after.t, scaled(r.after.measurement)});
    ps.series.push_back({"on derrick's rig model", on_rig.t, scaled(on_rig.measurement)});
    // Both runs sample at the scenario's controller instants, so they align sample by sample.
    std::vector<double> diff(std::min(on_rig.measurement.size(), r.after.measurement.size()));
    for (size_t k = 0; k < diff.size(); ++k) diff[k] = (on_rig.measurement[k] - r.after.measurement[k]) * to_display;
    PlotSeries d{"rig - identified", std::vector<double>(r.after.t.begin(), r.after.t.begin() + diff.size()), diff};
    d.axis = PlotAxis::kLower;
    ps.series.push_back(d);
    figures.emplace_back(ps.title, dir.Plot(ps, "response_on_rig_" + r.scenario->name));
  }
  summary["rig_check"] = {{"plant", "the job's [rig], derrick's hoist (3.1)-(3.19)"},
                          {"gravity_compensation", true},
                          {"scenarios", rows_json}};
  report.Heading(2, "The tuned gains on derrick's rig model (the identified model's check, chapter 10)")
      .Paragraph("The gains were tuned on " + spec.setup.identified_name + ". Here each scenario runs with them on the " +
                 "physical model of the job's [rig] (derrick's hoist), with gravity compensation (3.19) " +
                 "added, since the identified model works in deviations from the holding torque.")
      .Table({"scenario", "ISE identified [(" + unit + ")^2.s]", "ISE rig", "IAE identified [" + unit + ".s]", "IAE rig",
              "RMS effort identified [N.m]", "RMS effort rig"},
             rows);
  for (const auto& [title, files] : figures) report.Image(title, files);
  summary["plots"] = dir.plot_files();
}

}  // namespace derrick::app
