#include "simulate/greybox_plant_job.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "derrick/identification/greybox_fit.h"
#include "derrick/identification/limit_cycle.h"
#include "derrick/input_error.h"
#include "derrick/units/units.h"
#include "job/greybox_model_json.h"
#include "job/model_json.h"
#include "job/resource_estimate.h"
#include "job/signal_spec.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/terminal_table.h"

namespace derrick::app {
namespace {

namespace id = identification;

std::string UnitOf(const id::GreyBoxQuantity& q) { return q.unit.empty() ? "1" : q.unit; }

double Rpm(double rad_per_s) { return rad_per_s * 30.0 / M_PI; }

// The unit a quantity logged in `unit` is plotted in: angular speeds in rpm, as drillers read
// them and as the jobs give them; the CSV stays in the model's units.
std::string PlotUnit(const std::string& unit) { return unit == "rad/s" ? "rpm" : unit; }

std::vector<double> InPlotUnit(const std::vector<double>& v, const std::string& unit) {
  if (PlotUnit(unit) == unit) return v;
  std::vector<double> out(v.size());
  for (size_t k = 0; k < v.size(); ++k) out[k] = units::FromSi(v[k], PlotUnit(unit));
  return out;
}

}  // namespace

bool IsGreyBoxPlantJob(const JobFile& job) {
  const auto plant = job.root().OptionalTable("plant");
  if (!plant || !plant->Has("type") || !plant->Has("model_file") || !plant->Has("model")) return false;
  try {
    if (plant->String("type") != "identified") return false;
    return IsGreyBoxEntry(FindModelJson(plant->InputFile("model_file"), plant->String("model")));
  } catch (const InputError&) {
    return false;  // the identified-model job reads [plant] again and reports it
  }
}

int RunGreyBoxPlantJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  const JobTable root = job.root();
  const std::string name = ReadFileSafeName(root, "name");
  const std::string description = root.String("description", "");
  const JobTable plant = root.Table("plant");
  plant.Choice("type", {"identified"}, "identified");
  const std::filesystem::path model_file = plant.InputFile("model_file");
  const std::string model_name = plant.String("model");
  GreyBoxEntry entry;
  try {
    entry = ReadGreyBoxEntry(FindModelJson(model_file, model_name), model_file);
  } catch (const InputError& e) {
    plant.Fail(ModelKeyOf(e), e.what());
  }
  const id::GreyBoxModel& model = *entry.model;
  const id::GreyBoxSignature& sig = model.signature();

  std::vector<double> x0 = entry.initial_state;
  if (const auto init = plant.OptionalTable("initial_state")) {
    for (const std::string& k : init->Keys()) {
      const int i = id::GreyBoxSignature::IndexOf(sig.states, k);
      if (i < 0) {
        std::string names;
        for (const auto& q : sig.states) names += (names.empty() ? "" : ", ") + q.name;
        init->Fail(k, "is not a state of the model (states: " + names + ")");
      }
      x0[i] = init->Quantity(k, UnitOf(sig.states[i]));
    }
  }
  const JobTable simulation = root.Table("simulation");
  const double duration = simulation.PositiveQuantity("duration", "s");
  const double ts = simulation.PositiveQuantity("sample_time", "s", entry.sample_time);
  const int substeps = simulation.Int("substeps", entry.substeps);
  const double state_bound = simulation.Positive("state_bound", 1e12);
  if (substeps < 1 || substeps > 1000) simulation.Fail("substeps", "must be in 1 ... 1000");
  const JobTable scenario = root.Table("scenario");
  const std::optional<JobTable> inputs_table = scenario.OptionalTable("inputs");
  std::vector<std::optional<sim::Signal>> signals(sig.inputs.size());
  if (inputs_table) {
    for (const std::string& k : inputs_table->Keys()) {
      const int i = id::GreyBoxSignature::IndexOf(sig.inputs, k);
      if (i < 0) {
        std::string names;
        for (const auto& q : sig.inputs) names += (names.empty() ? "" : ", ") + q.name + " [" + UnitOf(q) + "]";
        inputs_table->Fail(k, "is not an input of the model (inputs: " + names + ")");
      }
    }
    for (size_t i = 0; i < sig.inputs.size(); ++i) {
      if (inputs_table->Has(sig.inputs[i].name)) signals[i] = ReadSignal(*inputs_table, sig.inputs[i].name, UnitOf(sig.inputs[i]));
    }
  }
  const ResourceLimits limits = ReadResourceLimits(root, options);
  job.CheckAllKeysUsed();

  const double samples = std::floor(duration / ts + 1e-9) + 1.0;
  if (samples < 2) {
    simulation.Fail("duration", FormatNumber(duration, 6) + " s is shorter than one sample (" + FormatNumber(ts, 6) +
                                    " s): nothing would be simulated");
  }
  ResourceEstimate estimate;
  estimate.steps = samples * substeps;
  estimate.steps_where = simulation.Where("duration");
  estimate.Add("time, inputs and outputs", samples * (1.0 + sig.inputs.size() + sig.outputs.size()) * 8.0,
               simulation.Where("duration"));
  CheckResources(estimate, limits, job.path().string());
  const size_t n = static_cast<size_t>(samples);

  id::GreyBoxRecord record;
  record.name = name;
  record.sample_time = ts;
  std::vector<double> time(n);
  for (size_t k = 0; k < n; ++k) time[k] = ts * static_cast<double>(k);
  for (size_t i = 0; i < sig.inputs.size(); ++i) {
    std::vector<double> u(n, 0.0);
    if (signals[i]) {
      for (size_t k = 0; k < n; ++k) u[k] = (*signals[i])(time[k]);
    }
    record.inputs.push_back(std::move(u));
  }
  record.outputs.assign(sig.outputs.size(), {});
  record.initial_state = x0;
  std::vector<std::vector<double>> y;
  try {
    y = id::SimulateGreyBox(model, entry.parameters, record, x0, substeps);
  } catch (const DivergenceError& d) {
    plant.Fail("model_file", model_file.string() + ", model '" + model_name + "': the free run diverges (" + d.what() +
                                 "): the inputs take the model where it was not fitted, or the sample time is too long for it");
  }
  for (size_t j = 0; j < y.size(); ++j) {
    for (size_t k = 0; k < y[j].size(); ++k) {
      if (std::isfinite(y[j][k]) && std::abs(y[j][k]) <= state_bound) continue;
      plant.Fail("model_file", model_file.string() + ", model '" + model_name + "': the output " + sig.outputs[j].name +
                                   " = " + FormatNumber(y[j][k], 6) + " at t = " + FormatNumber(time[k], 6) +
                                   " s is not finite or beyond [simulation] state_bound = " + FormatNumber(state_bound, 6) +
                                   ": the inputs take the model where it was not fitted");
    }
  }

  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  std::vector<Column> columns = {{"time", "s", time}};
  for (size_t i = 0; i < sig.inputs.size(); ++i) columns.push_back({sig.inputs[i].name, UnitOf(sig.inputs[i]), record.inputs[i]});
  for (size_t j = 0; j < sig.outputs.size(); ++j) columns.push_back({sig.outputs[j].name, UnitOf(sig.outputs[j]), y[j]});
  WriteCsv(dir.PathFor("timeseries.csv"), columns);

  nlohmann::json summary = NewJobSummary(name, "simulate", job);
  summary["resources"] = ResourceJson(estimate, limits);
  summary["description"] = description;
  summary["plant"] = {{"type", "identified"}, {"kind", "greybox"}, {"model_file", model_file.string()},
                      {"model", model_name}, {"source", entry.source}, {"sample_time_s", ts}, {"substeps", substeps}};
  nlohmann::json x0_json = nlohmann::json::array(), in_json = nlohmann::json::array();
  for (size_t i = 0; i < sig.states.size(); ++i) {
    x0_json.push_back({{"name", sig.states[i].name}, {"unit", UnitOf(sig.states[i])}, {"value", x0[i]}});
  }
  for (size_t i = 0; i < sig.inputs.size(); ++i) {
    in_json.push_back({{"name", sig.inputs[i].name}, {"unit", UnitOf(sig.inputs[i])}, {"given", signals[i].has_value()}});
  }
  summary["initial_state"] = x0_json;
  summary["inputs"] = in_json;
  summary["samples"] = n;

  ReportBuilder report;
  report.Heading(1, "simulate: " + name);
  if (!description.empty()) report.Paragraph(description);
  std::string zero_inputs;
  for (size_t i = 0; i < sig.inputs.size(); ++i) {
    if (!signals[i]) zero_inputs += (zero_inputs.empty() ? "" : ", ") + sig.inputs[i].name;
  }
  report.Paragraph("Grey-box model '" + model_name + "' (" + sig.name + ") from " + model_file.string() +
                   ", with its fitted parameters, run free from its " +
                   (plant.OptionalTable("initial_state") ? "given" : "fitted") + " initial state over " +
                   FormatNumber(duration, 6) + " s, sample time " + FormatNumber(ts, 6) + " s, RK4 with " +
                   std::to_string(substeps) + " steps per sample." +
                   (zero_inputs.empty() ? "" : " Inputs the job does not give are zero: " + zero_inputs + "."));
  std::vector<std::vector<std::string>> rows;
  nlohmann::json outputs_json = nlohmann::json::array();
  std::vector<PlotFiles> figures;
  for (size_t j = 0; j < sig.outputs.size(); ++j) {
    const std::vector<double>& v = y[j];
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    const std::string unit = UnitOf(sig.outputs[j]);
    outputs_json.push_back({{"name", sig.outputs[j].name}, {"unit", unit}, {"min", *lo}, {"max", *hi},
                            {"mean", sum / static_cast<double>(n)}, {"final", v.back()}});
    rows.push_back({sig.outputs[j].name + " [" + unit + "]", FormatNumber(*lo, 5), FormatNumber(*hi, 5),
                    FormatNumber(sum / static_cast<double>(n), 5), FormatNumber(v.back(), 5)});
    PlotSpec ps;
    ps.title = model_name + ": " + sig.outputs[j].name + " (free run)";
    ps.x_label = "time [s]";
    ps.y_label = sig.outputs[j].name + " [" + PlotUnit(unit) + "]";
    ps.series.push_back({sig.outputs[j].name, time, InPlotUnit(v, unit)});
    // An input in the same unit is what the output is compared with (the bit speed with the top speed).
    for (size_t i = 0; i < sig.inputs.size(); ++i) {
      if (signals[i] && UnitOf(sig.inputs[i]) == unit) {
        PlotSeries ref{sig.inputs[i].name + " (input)", time, InPlotUnit(record.inputs[i], unit)};
        ref.dashed = true;
        ps.series.push_back(ref);
      }
    }
    figures.push_back(dir.Plot(ps, "output_" + sig.outputs[j].name));
  }
  summary["outputs"] = outputs_json;
  const std::vector<std::string> headers = {"output", "min", "max", "mean", "final"};
  report.Table(headers, rows);

  std::string cycle_line;
  const int bit = id::GreyBoxSignature::IndexOf(sig.outputs, "bit_speed");
  // A run of fewer than 3 samples (a sample time near the duration) has no cycle to measure: the
  // statistics are left out rather than failing the run with their own range message.
  if (bit >= 0 && y[bit].size() >= 3) {
    const double stick_threshold = 1.0 * M_PI / 30.0;  // 1 rpm, as identify's default
    const id::LimitCycleStats c = id::MeasureLimitCycle(y[bit], ts, stick_threshold);
    summary["limit_cycle"] = {{"cycles", c.cycles}, {"period_s", c.period_s}, {"stick_fraction", c.stick_fraction},
                              {"mean_peak_rad_per_s", c.mean_peak}, {"mean_rad_per_s", c.mean},
                              {"stick_threshold_rad_per_s", stick_threshold}};
    const std::vector<std::string> ch = {"cycles", "period [s]", "stick fraction", "mean peak [rpm]", "mean [rpm]"};
    // Without a complete cycle there is no period or peak: "-" (summary.json: NaN, as identify's).
    auto cell = [&](double v, int digits) { return c.cycles > 0 ? FormatNumber(v, digits) : std::string("-"); };
    const std::vector<std::string> cr = {std::to_string(c.cycles), cell(c.period_s, 4),
                                         FormatNumber(c.stick_fraction, 3), cell(Rpm(c.mean_peak), 4),
                                         FormatNumber(Rpm(c.mean), 4)};
    report.Heading(2, "Stick-slip limit cycle of the bit speed (stuck below 1 rpm)").Table(ch, {cr});
    cycle_line = TerminalTable(ch, {cr});
  }
  for (size_t j = 0; j < figures.size(); ++j) report.Image("output_" + sig.outputs[j].name, figures[j]);
  summary["timeseries_csv"] = "timeseries.csv";
  summary["plots"] = dir.plot_files();
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick simulate: " << name << " -> " << out.string() << "\n" << TerminalTable(headers, rows) << cycle_line;
  }
  if (summary_out) *summary_out = summary;
  return kExitOk;
}

std::string GreyBoxPlantHelp() {
  return "[plant] type = \"identified\" with a grey-box model (derrick identify's [greybox] jobs): model_file, model\n"
         "  (the entry's name, e.g. \"torsional_rig/stribeck\"), initial_state = { <state> = value (SI) } (optional;\n"
         "  default the fitted one); [simulation] duration (s), sample_time (s, default the fit data's), state_bound\n"
         "  (1e12: an output beyond it is a model run outside where it was fitted, exit 2), substeps\n"
         "  (default the fit's); [scenario.inputs] <input> = <signal> in the input's unit (an input not named is zero)\n";
}

}  // namespace derrick::app
