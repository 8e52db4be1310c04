#include "simulate/identified_model_job.h"

#include <algorithm>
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
  const JobTable scenario = root.Table("scenario");
  try {
    s.entry = ReadIdentifiedModel(s.model_file, s.model_name);
  } catch (const InputError& e) {
    plant.Fail("model_file", e.what());
  }
  // The scenario gives one input signal and the figures draw one output: a model of several
  // channels (a MIMO nlss or narx) has no single-signal run.
  if (s.entry.inputs.size() > 1 || s.entry.outputs.size() > 1) {
    plant.Fail("model", "model '" + s.model_name + "' maps " + std::to_string(s.entry.inputs.size()) + " inputs to " +
                            std::to_string(s.entry.outputs.size()) +
                            " outputs; simulate runs a single-input, single-output identified model as the plant");
  }
  s.input_unit = s.entry.input.unit.empty() ? "1" : s.entry.input.unit;
  s.input = ReadSignal(scenario, "input", s.input_unit);
  s.limits = ReadResourceLimits(root, options);
  job.CheckAllKeysUsed();

  s.sample_time = SampleTimeOf(s.entry.model);
  s.samples = std::floor(s.duration / s.sample_time + 1e-9) + 1.0;
  if (s.samples > 1e8) {
    simulation.Fail("duration", "is " + FormatNumber(s.samples, 4) + " samples of the model's " +
                                    FormatNumber(s.sample_time, 4) + " s: at most 1e8");
  }
  s.estimate.steps = s.samples;
  s.estimate.steps_where = simulation.Where("duration");
  s.estimate.Add("time, input and output", s.samples * 3.0 * 8.0, simulation.Where("duration"));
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
  const std::string& in_unit = spec.input_unit;
  const sim::Signal& input = spec.input;
  const double duration = spec.duration, ts = spec.sample_time, steps = spec.samples;
  const ResourceEstimate& estimate = spec.estimate;
  const ResourceLimits& limits = spec.limits;
  const size_t n = static_cast<size_t>(steps);
  std::vector<double> time(n), u(n);
  for (size_t k = 0; k < n; ++k) {
    time[k] = ts * static_cast<double>(k);
    u[k] = input(time[k]);
  }
  const std::vector<double> y = SimulateIdentified(entry.model, u);
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min, y_sum = 0.0;
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(y[k])) {
      throw InputError(model_file.string() + ", model '" + model_name + "': the output is not finite at t = " +
                       FormatNumber(time[k], 6) + " s (an unstable model)");
    }
    y_min = std::min(y_min, y[k]);
    y_max = std::max(y_max, y[k]);
    y_sum += y[k];
  }

  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  const std::string in_name = entry.input.name.empty() ? "input" : entry.input.name;
  const std::string out_name = entry.output.name.empty() ? "output" : entry.output.name;
  const std::string out_unit = entry.output.unit.empty() ? "1" : entry.output.unit;
  WriteCsv(dir.PathFor("timeseries.csv"), {{"time", "s", time}, {in_name, in_unit, u}, {out_name, out_unit, y}});
  PlotSpec ps;
  ps.title = "Identified model " + model_name + ": " + out_name + " for the scenario input";
  ps.x_label = "time [s]";
  ps.y_label = out_name + " [" + out_unit + "]";
  ps.y2_label = in_name + " [" + in_unit + "]";
  ps.series.push_back({out_name, time, y});
  PlotSeries in_series{in_name, time, u};
  in_series.axis = PlotAxis::kY2;
  ps.series.push_back(in_series);
  const PlotFiles response = dir.Plot(ps, "response");

  nlohmann::json summary = NewJobSummary(name, "simulate", job);
  summary["resources"] = ResourceJson(estimate, limits);
  summary["description"] = description;
  summary["plant"] = {{"type", "identified"}, {"model_file", model_file.string()}, {"model", model_name},
                      {"sample_time_s", ts}};
  summary["samples"] = n;
  summary["output"] = {{"name", out_name}, {"unit", out_unit}, {"min", y_min}, {"max", y_max},
                       {"mean", y_sum / static_cast<double>(n)}, {"final", y.back()}};
  summary["timeseries_csv"] = "timeseries.csv";
  summary["plots"] = dir.plot_files();
  ReportBuilder report;
  report.Heading(1, "simulate: " + name);
  if (!description.empty()) report.Paragraph(description);
  report.Paragraph("Identified model '" + model_name + "' from " + model_file.string() + ", sample time " +
                   FormatNumber(ts, 6) + " s, free run from rest over " + FormatNumber(duration, 6) + " s.");
  report.Table({"output", "min [" + out_unit + "]", "max [" + out_unit + "]", "final [" + out_unit + "]"},
               {{out_name, FormatNumber(y_min, 5), FormatNumber(y_max, 5), FormatNumber(y.back(), 5)}});
  report.Image("response", response);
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
         "  [simulation] duration (s); [scenario] input = <signal> in the model's input unit: the model open loop\n"
         "  (a single-input, single-output model: a multi-channel nlss or narx model is refused).\n"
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
