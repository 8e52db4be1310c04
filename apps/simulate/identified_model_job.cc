#include "simulate/identified_model_job.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>

#include "derrick/input_error.h"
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

namespace derrick::app {

bool IsIdentifiedPlantJob(const JobFile& job) {
  // With a controller the model is a plant of the closed-loop simulation (simulate_spec.h).
  const JobTable root = job.root();
  const auto plant = root.OptionalTable("plant");
  return plant && plant->Has("type") && plant->String("type") == "identified" && !root.Has("controller") &&
         !root.Has("compare");
}

IdentifiedModelJobSpec ReadIdentifiedModelJob(const JobFile& job, const RunOptions& options) {
  IdentifiedModelJobSpec s;
  const JobTable root = job.root();
  s.name = ReadFileSafeName(root, "name");
  s.description = root.String("description", "");
  const JobTable plant = root.Table("plant");
  plant.Choice("type", {"identified"}, "identified");
  s.model_file = plant.InputFile("model_file");
  s.model_name = plant.String("model");
  const JobTable simulation = root.Table("simulation");
  s.duration = simulation.Positive("duration");
  s.state_bound = simulation.Positive("state_bound", s.state_bound);
  s.model_where = plant.Where("model_file");
  const JobTable scenario = root.Table("scenario");
  try {
    s.entry = ReadIdentifiedModel(s.model_file, s.model_name);
  } catch (const InputError& e) {
    plant.Fail(ModelKeyOf(e), e.what());
  }
  s.inputs = s.entry.inputs.size() > 1 ? s.entry.inputs : std::vector<ModelChannel>{s.entry.input};
  s.outputs = s.entry.outputs.size() > 1 ? s.entry.outputs : std::vector<ModelChannel>{s.entry.output};
  for (std::vector<ModelChannel>* list : {&s.inputs, &s.outputs}) {
    for (size_t i = 0; i < list->size(); ++i) {
      ModelChannel& c = (*list)[i];
      if (c.unit.empty()) c.unit = "1";
      if (c.name.empty()) c.name = (list == &s.inputs ? "input" : "output") + (list->size() > 1 ? std::to_string(i + 1) : "");
    }
  }
  if (s.inputs.size() == 1) {
    s.input_signals.push_back(ReadSignal(scenario, "input", s.inputs[0].unit));
  } else {
    // One signal per input channel, by the channel's name in the data the model was fitted to.
    if (scenario.Has("input")) {
      scenario.Fail("input", "model '" + s.model_name + "' has " + std::to_string(s.inputs.size()) +
                                 " inputs: give one signal each, inputs = { " + s.inputs[0].name + " = ..., " +
                                 s.inputs[1].name + " = ... }");
    }
    const JobTable inputs = scenario.Table("inputs");
    for (const ModelChannel& c : s.inputs) s.input_signals.push_back(ReadSignal(inputs, c.name, c.unit));
  }
  s.limits = ReadResourceLimits(root, options);
  job.CheckAllKeysUsed();

  s.sample_time = SampleTimeOf(s.entry.model);
  s.samples = std::floor(s.duration / s.sample_time + 1e-9) + 1.0;
  if (s.samples < 2) {
    simulation.Fail("duration", FormatNumber(s.duration, 6) + " s is shorter than one sample of the model (" +
                                    FormatNumber(s.sample_time, 6) + " s): nothing would be simulated");
  }
  if (s.samples > 1e8) {
    simulation.Fail("duration", "is " + FormatNumber(s.samples, 4) + " samples of the model's " +
                                    FormatNumber(s.sample_time, 4) + " s: at most 1e8");
  }
  s.estimate.steps = s.samples;
  s.estimate.steps_where = simulation.Where("duration");
  s.estimate.Add("time, inputs and outputs", s.samples * (1.0 + s.inputs.size() + s.outputs.size()) * 8.0,
                 simulation.Where("duration"));
  CheckResources(s.estimate, s.limits, job.path().string());
  return s;
}

int RunIdentifiedModelJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  const IdentifiedModelJobSpec spec = ReadIdentifiedModelJob(job, options);
  const std::string& name = spec.name;
  const std::string& description = spec.description;
  const std::filesystem::path& model_file = spec.model_file;
  const std::string& model_name = spec.model_name;
  const IdentifiedModelEntry& entry = spec.entry;
  const double duration = spec.duration, ts = spec.sample_time, steps = spec.samples;
  const ResourceEstimate& estimate = spec.estimate;
  const ResourceLimits& limits = spec.limits;
  const size_t n = static_cast<size_t>(steps);
  std::vector<double> time(n);
  std::vector<std::vector<double>> u(spec.inputs.size(), std::vector<double>(n));
  for (size_t k = 0; k < n; ++k) {
    time[k] = ts * static_cast<double>(k);
    for (size_t i = 0; i < u.size(); ++i) u[i][k] = spec.input_signals[i](time[k]);
  }
  const std::vector<std::vector<double>> y = SimulateIdentifiedChannels(entry.model, u);
  struct Range {
    double min = std::numeric_limits<double>::infinity(), max = -std::numeric_limits<double>::infinity(), sum = 0.0;
  };
  std::vector<Range> ranges(y.size());
  for (size_t j = 0; j < y.size(); ++j) {
    for (size_t k = 0; k < n; ++k) {
      // An unstable model is the job's input, found by running it: exit 2 at its key (nothing written).
      if (!std::isfinite(y[j][k]) || std::abs(y[j][k]) > spec.state_bound) {
        throw InputError(spec.model_where + " " + model_file.string() + ", model '" + model_name + "': the output " +
                         spec.outputs[j].name + " = " + FormatNumber(y[j][k], 6) + " at t = " + FormatNumber(time[k], 6) +
                         " s is not finite or beyond [simulation] state_bound = " + FormatNumber(spec.state_bound, 6) +
                         " (an unstable model)");
      }
      ranges[j].min = std::min(ranges[j].min, y[j][k]);
      ranges[j].max = std::max(ranges[j].max, y[j][k]);
      ranges[j].sum += y[j][k];
    }
  }

  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  std::vector<Column> columns{{"time", "s", time}};
  for (size_t i = 0; i < u.size(); ++i) columns.push_back({spec.inputs[i].name, spec.inputs[i].unit, u[i]});
  for (size_t j = 0; j < y.size(); ++j) columns.push_back({spec.outputs[j].name, spec.outputs[j].unit, y[j]});
  WriteCsv(dir.PathFor("timeseries.csv"), columns);
  // One figure per output, with the inputs on the second axis (one axis: the inputs share a unit
  // in every model derrick fits from one record, or the figure names each one's).
  std::vector<PlotFiles> responses;
  for (size_t j = 0; j < y.size(); ++j) {
    const ModelChannel& o = spec.outputs[j];
    PlotSpec ps;
    ps.title = "Identified model " + model_name + ": " + o.name + " for the scenario input" + (u.size() > 1 ? "s" : "");
    ps.x_label = "time [s]";
    ps.y_label = o.name + " [" + o.unit + "]";
    std::string in_label;
    for (const ModelChannel& c : spec.inputs) in_label += (in_label.empty() ? "" : ", ") + c.name + " [" + c.unit + "]";
    ps.y2_label = in_label;
    ps.series.push_back({o.name, time, y[j]});
    for (size_t i = 0; i < u.size(); ++i) {
      PlotSeries in_series{spec.inputs[i].name, time, u[i]};
      in_series.axis = PlotAxis::kY2;
      ps.series.push_back(in_series);
    }
    // The channel's name in the file name, as far as a file name can carry it (models.json takes
    // the names from a CSV's header, which may hold anything).
    std::string file = "response_";
    for (char ch : o.name) file += std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' ? ch : '_';
    responses.push_back(dir.Plot(ps, y.size() > 1 ? file : std::string("response")));
  }

  nlohmann::json summary = NewJobSummary(name, "simulate", job);
  summary["resources"] = ResourceJson(estimate, limits);
  summary["description"] = description;
  summary["plant"] = {{"type", "identified"}, {"model_file", model_file.string()}, {"model", model_name},
                      {"sample_time_s", ts}};
  summary["samples"] = n;
  nlohmann::json outputs = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  for (size_t j = 0; j < y.size(); ++j) {
    const ModelChannel& o = spec.outputs[j];
    outputs.push_back({{"name", o.name}, {"unit", o.unit}, {"min", ranges[j].min}, {"max", ranges[j].max},
                       {"mean", ranges[j].sum / static_cast<double>(n)}, {"final", y[j].back()}});
    rows.push_back({o.name, o.unit, FormatNumber(ranges[j].min, 5), FormatNumber(ranges[j].max, 5), FormatNumber(y[j].back(), 5)});
  }
  summary["output"] = outputs[0];  // the single output of a SISO model, as before
  summary["outputs"] = outputs;
  summary["timeseries_csv"] = "timeseries.csv";
  summary["plots"] = dir.plot_files();
  ReportBuilder report;
  report.Heading(1, "simulate: " + name);
  if (!description.empty()) report.Paragraph(description);
  report.Paragraph("Identified model '" + model_name + "' from " + model_file.string() + ", sample time " +
                   FormatNumber(ts, 6) + " s, free run from rest over " + FormatNumber(duration, 6) + " s.");
  report.Table({"output", "unit", "min", "max", "final"}, rows);
  for (size_t j = 0; j < responses.size(); ++j) report.Image("response of " + spec.outputs[j].name, responses[j]);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) std::cout << "derrick simulate: " << name << " -> " << out.string() << "\n";
  if (summary_out) *summary_out = summary;
  return kExitOk;
}

std::string IdentifiedPlantHelp() {
  return "[plant] type = \"identified\": run a model of `derrick identify` as the plant\n"
         "  model_file = \"out/<job>/models.json\" (relative to the job file), model = \"<name>\"\n"
         "  [simulation] duration (s), state_bound = 1e12 (an output beyond it, or not finite, is an unstable model:\n"
         "  exit 2 at model_file); [scenario] input = <signal> in the model's input unit: the model open loop;\n"
         "  a model of several inputs (a MIMO narx or nlss) takes inputs = { <input name> = <signal>, ... }, one\n"
         "  per input, and gives every output (timeseries.csv, a response figure per output).\n"
         "  With [controller.drawworks] (or [controller] from = \"tuned.toml\"), a model from the drawworks\n"
         "  torque (N.m) to the hook speed (m/s) is instead the plant of the closed loop, as type = \"hoist\" is\n"
         "  ([simulation] dt, duration, sample_time; [scenario] hook_speed_reference, drawworks_torque;\n"
         "  initial_hook_position), without gravity compensation (the model is in deviations): an OE model in its\n"
         "  continuous form, a NARX, nlss (SISO), HW or WH model at its own sample time (a whole number of steps dt;\n"
         "  the torque sampled and held, the speed held; its output must lag its input by a sample)\n"
         "[controller] from = \"out/<tune job>/tuned.toml\": the controllers (gains or gain schedule) a tune wrote,\n"
         "  instead of [controller.*] tables here (relative to this file)\n";
}

}  // namespace derrick::app
