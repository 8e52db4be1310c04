#include "identify/greybox_job.h"

#include "identify/greybox_spec.h"
#include "identify/identify_job.h"
#include "job/experiment_spec.h"
#include "job/greybox_model_json.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "derrick/identification/greybox_fit.h"
#include "derrick/identification/limit_cycle.h"
#include "derrick/identification/torsional_rig_model.h"
#include "derrick/identification/validation.h"
#include "derrick/input_error.h"
#include "support/csv_writer.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "support/terminal_table.h"
#include "job/resource_estimate.h"

namespace derrick::app {
namespace {

namespace id = identification;

// The fitted-kind initial states of a record the fit did not see, from its first init_samples
// samples with the parameters fixed (MATLAB's compare with an estimated initial state).
std::vector<double> WindowState(const LawSpec& l, const id::GreyBoxFit& fit, const GreyBoxJob& g,
                                const id::GreyBoxRecord& record) {
  std::vector<double> x0 = record.initial_state;
  bool any = false;
  for (double v : x0) any = any || std::isnan(v);
  if (!any) return x0;
  if (g.init_samples < 3) {
    for (size_t i = 0; i < x0.size(); ++i) {
      if (std::isnan(x0[i])) x0[i] = g.states[i].bounds.initial;
    }
    return x0;
  }
  id::GreyBoxRecord window = record;
  for (auto& s : window.inputs) s.resize(g.init_samples);
  for (auto& s : window.outputs) {
    if (!s.empty()) s.resize(g.init_samples);
  }
  id::GreyBoxFitSpec spec;
  spec.parameters = l.parameters;
  for (size_t i = 0; i < spec.parameters.size(); ++i) spec.parameters[i].initial = fit.parameters[i];
  spec.free.assign(spec.parameters.size(), false);
  spec.output_weights = fit.output_weights;
  for (const StateSpec& s : g.states) spec.initial_state_bounds.push_back(s.bounds);
  spec.substeps = g.substeps;
  spec.max_iterations = 50;
  const id::GreyBoxFit w = id::FitGreyBox(*l.model, {window}, spec);
  return w.initial_states[0];
}

nlohmann::json LimitCycleJson(const id::LimitCycleStats& s) {
  return {{"cycles", s.cycles},
          {"period_s", s.period_s},
          {"stick_fraction", s.stick_fraction},
          {"mean_peak_bit_speed_rad_per_s", s.mean_peak},
          {"mean_peak_bit_speed_rpm", s.mean_peak * 30.0 / M_PI},
          {"mean_bit_speed_rad_per_s", s.mean}};
}

// A law whose right-hand side or output is not finite where the fit starts (the first sample of an
// estimation record, the initial parameters and states): which equation, and the values it saw.
// Without it the fit reports only that the start cannot be simulated, and names no equation.
void CheckFiniteAtStart(const JobFile& job, const LawSpec& l, const GreyBoxJob& g,
                        const std::vector<id::GreyBoxRecord>& estimation) {
  const id::GreyBoxSignature& s = l.model->signature();
  std::vector<double> p(l.parameters.size()), xdot(s.states.size()), y(s.outputs.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = l.parameters[i].initial;
  for (const id::GreyBoxRecord& r : estimation) {
    std::vector<double> x = r.initial_state, u(s.inputs.size());
    for (size_t i = 0; i < x.size(); ++i) {
      if (std::isnan(x[i])) x[i] = g.states[i].bounds.initial;
    }
    for (size_t i = 0; i < u.size(); ++i) u[i] = r.inputs[i].front();
    l.model->Derivatives(x.data(), u.data(), p.data(), xdot.data());
    l.model->Outputs(x.data(), u.data(), p.data(), y.data());
    auto values = [&] {
      std::string v;
      auto add = [&](const std::vector<id::GreyBoxQuantity>& q, const std::vector<double>& a) {
        for (size_t i = 0; i < q.size(); ++i) v += (v.empty() ? "" : ", ") + q[i].name + " = " + FormatNumber(a[i], 6);
      };
      add(s.states, x);
      add(s.inputs, u);
      add(s.parameters, p);
      return v;
    };
    auto fail = [&](const std::string& table, const std::string& name, const char* what, double v) {
      const std::string message = std::string(what) + " of '" + name + "' is " + FormatNumber(v, 6) +
                                  " at the start of '" + r.name + "' (" + values() +
                                  "): the fit cannot start there; change the expression, the initial values or bounds";
      const JobTable gb = job.root().Table("greybox");
      if (l.label == "expression") gb.Table(table).Fail(name, message);
      gb.Fail("parameters", message);
    };
    for (size_t i = 0; i < xdot.size(); ++i) {
      if (!std::isfinite(xdot[i])) fail("equations", s.states[i].name, "the derivative", xdot[i]);
    }
    for (size_t i = 0; i < y.size(); ++i) {
      if (!std::isfinite(y[i])) fail("output_equations", s.outputs[i].name, "the output", y[i]);
    }
  }
}

std::string Rpm(double rad_per_s) { return FormatNumber(rad_per_s * 30.0 / M_PI, 4); }

}  // namespace

void CheckGreyBoxJob(const JobFile& job) {
  ReadGreyBoxJob(job);
  job.CheckAllKeysUsed();
}

// What the fits will need at worst: per law, every start runs its iteration limit, each iteration
// one Jacobian pass (the model integrated over every record at its substeps, with a Jet of the
// free parameters) and a trial; the Monte Carlo refits as many again. The Jacobian of the
// longest law is held at once.
ResourceEstimate EstimateGreyBoxResources(const GreyBoxJob& g, const JobFile& job) {
  ResourceEstimate e;
  double samples = 0, columns = 0;
  for (const GreyBoxExperiment& x : g.experiments) {
    samples += static_cast<double>(x.data.rows());
    columns += static_cast<double>(x.data.rows() * (x.data.channels.size() + 1));
  }
  double steps = 0, jacobian = 0;
  for (const LawSpec& l : g.laws) {
    const double free = static_cast<double>(std::count(l.free.begin(), l.free.end(), true));
    steps += samples * g.substeps * 2.0 * g.max_iterations * g.starts * (1.0 + g.monte_carlo);
    jacobian = std::max(jacobian, samples * static_cast<double>(g.outputs.size()) * free * 8.0);
  }
  const JobTable gb = job.root().Table("greybox");
  const std::string where = gb.Where(gb.Has("max_iterations") ? "max_iterations" : "");
  e.steps = steps;
  e.steps_where = where;
  e.Add("the records", columns * 8.0);
  e.Add("Jacobian", jacobian, where);
  return e;
}

int RunGreyBoxJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary_out) {
  GreyBoxJob g = ReadGreyBoxJob(job);
  job.CheckAllKeysUsed();
  const ResourceEstimate estimate = EstimateGreyBoxResources(g, job);
  const ResourceLimits limits = ReadResourceLimits(job.root(), options);
  CheckResources(estimate, limits, job.path().string());
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / g.name : options.out_dir;
  OutputDirectory dir(out, job.inputs(), options.plots);
  ProgressPrinter progress("identify " + g.name, ProgressOptions{options.quiet});
  nlohmann::json summary = NewJobSummary(g.name, "identify", job);
  summary["description"] = g.description;
  summary["resources"] = ResourceJson(estimate, limits);
  const id::GreyBoxSignature& sig = g.laws.front().model->signature();
  const int bit_speed = id::GreyBoxSignature::IndexOf(sig.outputs, "bit_speed");
  const int bit_torque = id::GreyBoxSignature::IndexOf(sig.outputs, "bit_torque");
  // The measured outputs; the first is the one laws are ranked and plotted by.
  std::vector<int> measured;
  for (size_t j = 0; j < g.outputs.size(); ++j) {
    if (!g.outputs[j].channel.empty()) measured.push_back(static_cast<int>(j));
  }
  const int lead = measured.front();
  // Speeds are shown in rpm, as a drilling engineer reads them.
  auto display = [&](int j) { return sig.outputs[j].unit == "rad/s" ? 30.0 / M_PI : 1.0; };
  auto display_unit = [&](int j) { return sig.outputs[j].unit == "rad/s" ? std::string("rpm") : sig.outputs[j].unit; };

  nlohmann::json exp_json = nlohmann::json::array();
  std::vector<id::GreyBoxRecord> records, estimation;
  std::vector<int> pieces;  // per experiment: the estimation records it gave (0: a validation one)
  struct Headline {
    std::string law, status;
    double validation_fit, cost;
  };
  std::vector<Headline> headline;  // what the terminal shows
  for (const GreyBoxExperiment& e : g.experiments) {
    nlohmann::json spikes = nlohmann::json::array();
    for (const io::SpikeRepairReport& s : e.spikes) {
      spikes.push_back({{"channel", s.channel},
                        {"flagged_samples", s.flagged_samples},
                        {"repaired_samples", s.repaired_samples},
                        {"segments", s.segments.size()},
                        {"segments_out_of_range", s.out_of_range}});
    }
    exp_json.push_back({{"name", e.name}, {"role", e.role}, {"source", e.data.source}, {"samples", e.data.rows()},
                        {"sample_time_s", e.data.sample_time}, {"from_s", e.data.index.front()},
                        {"to_s", e.data.index.back()}, {"spike_repair", spikes}});
    records.push_back(RecordOf(g, e));
    if (e.role == "estimation") {
      std::vector<id::GreyBoxRecord> windows = SplitRecord(g, records.back());
      pieces.push_back(static_cast<int>(windows.size()));
      for (id::GreyBoxRecord& w : windows) estimation.push_back(std::move(w));
    } else {
      pieces.push_back(0);
    }
  }
  summary["experiments"] = exp_json;

  ReportBuilder report;
  report.Heading(1, "Grey-box identification: " + g.name);
  if (!g.description.empty()) report.Paragraph(g.description);
  const bool rig = sig.name.rfind("torsional_rig", 0) == 0;
  report.Paragraph(std::string(rig ? "Model: the torsional rig, a string driven by the measured top speed, with each bit law"
                                   : "Model: the job's own equations") +
                   " fitted on the estimation experiments by simulation error (free run, RK4 with " +
                   std::to_string(g.substeps) + " steps per sample) and validated free-run on every experiment.");

  nlohmann::json laws_json = nlohmann::json::array(), models_json = nlohmann::json::array();
  std::vector<std::vector<std::string>> table, cycles_table, parameter_rows;
  std::vector<std::string> headers = {"law", "free parameters", "cost", "AIC", "status"};
  for (int j : measured) {
    for (const GreyBoxExperiment& e : g.experiments) {
      headers.push_back(sig.outputs[j].name + " fit % " + e.name + " (" + e.role + ")");
    }
  }
  for (int j : measured) {
    for (const GreyBoxExperiment& e : g.experiments) {
      headers.push_back(sig.outputs[j].name + " RMS [" + sig.outputs[j].unit + "] " + e.name);
    }
  }
  int best_law = -1;
  double best_validation = -INFINITY;
  std::vector<std::vector<std::vector<std::vector<double>>>> simulated(g.laws.size());  // [law][record][output][k]
  std::vector<std::vector<std::vector<double>>> states(g.laws.size());
  bool all_ok = true;
  std::vector<std::string> unconverged_fits;  // a model, but its optimality test did not hold: said on stderr
  for (size_t li = 0; li < g.laws.size(); ++li) {
    const LawSpec& l = g.laws[li];
    const id::GreyBoxSignature& ls = l.model->signature();
    progress.Fraction(static_cast<long>(li), static_cast<long>(g.laws.size()), "fitting " + ls.name);
    id::GreyBoxFitSpec spec;
    spec.parameters = l.parameters;
    spec.free = l.free;
    for (const OutputMap& m : g.outputs) spec.output_weights.push_back(m.channel.empty() ? NAN : (m.noise > 0 ? 1.0 / m.noise : 0.0));
    for (const StateSpec& s : g.states) spec.initial_state_bounds.push_back(s.bounds);
    spec.substeps = g.substeps;
    spec.skip = g.skip;
    spec.starts = g.starts;
    spec.seed = g.seed;
    spec.max_iterations = g.max_iterations;
    spec.threads = options.threads;
    CheckFiniteAtStart(job, l, g, estimation);
    id::GreyBoxFit fit;
    try {
      fit = id::FitGreyBox(*l.model, estimation, spec);
    } catch (const InputError& e) {
      // No free parameter, or a start the model cannot be simulated from: the [greybox] table's values.
      job.root().Table("greybox").Fail({}, e.what());
    }
    all_ok = all_ok && fit.status != solvers::SolverStatus::kFailed;
    if (fit.status != solvers::SolverStatus::kFailed && fit.status != solvers::SolverStatus::kConverged) {
      unconverged_fits.push_back(l.label + " (" + ToString(fit.status) + ")");
    }
    std::optional<id::MonteCarloIntervals> mc;
    if (g.monte_carlo > 0) {
      progress.Update("Monte Carlo intervals of " + l.label);
      mc = id::GreyBoxMonteCarlo(*l.model, estimation, spec, fit, g.monte_carlo, g.seed + 1);
    }
    int free = 0;
    for (bool f : l.free) free += f ? 1 : 0;
    const int n = fit.uncertainty.residuals;
    const double aic = n * std::log(fit.final_cost / n) + 2.0 * fit.uncertainty.values.size();
    std::vector<std::string> row = {l.label, std::to_string(free), FormatNumber(fit.final_cost, 5),
                                    FormatNumber(aic, 6), ToString(fit.status)};
    // [measured output][experiment] cells of the table.
    std::vector<std::vector<std::string>> fit_cells(measured.size()), rms_cells(measured.size());
    nlohmann::json per = nlohmann::json::array();
    double validation_sum = 0;
    int validation_count = 0;
    size_t est_index = 0;
    for (size_t r = 0; r < records.size(); ++r) {
      const GreyBoxExperiment& e = g.experiments[r];
      // A whole estimation record has its fitted initial state; a split one, and a validation
      // record, have theirs estimated on the first init_samples.
      const bool whole = pieces[r] == 1;
      const std::vector<double> x0 = whole ? fit.initial_states[est_index] : WindowState(l, fit, g, records[r]);
      est_index += pieces[r];
      states[li].push_back(x0);
      std::vector<std::vector<double>> y;
      nlohmann::json pe = {{"experiment", e.name}, {"role", e.role}, {"initial_state", x0}};
      try {
        y = id::SimulateGreyBox(*l.model, fit.parameters, records[r], x0, g.substeps);
      } catch (const DivergenceError& d) {
        pe["diverged"] = d.what();
        for (size_t m = 0; m < measured.size(); ++m) fit_cells[m].push_back("diverged"), rms_cells[m].push_back("diverged");
        per.push_back(pe);
        simulated[li].push_back({});
        continue;
      }
      const int skip = whole ? g.skip : g.init_samples;
      nlohmann::json outputs = nlohmann::json::object();
      for (size_t j = 0; j < g.outputs.size(); ++j) {
        if (g.outputs[j].channel.empty()) continue;
        const std::vector<double>& meas = records[r].outputs[j];
        outputs[sig.outputs[j].name] = {{"fit_percent", id::FitPercent(meas, y[j], skip)},
                                        {"rms_error", id::RmsError(meas, y[j], skip)},
                                        {"unit", sig.outputs[j].unit}};
      }
      pe["outputs"] = outputs;
      for (size_t m = 0; m < measured.size(); ++m) {
        const int j = measured[m];
        fit_cells[m].push_back(FormatNumber(id::FitPercent(records[r].outputs[j], y[j], skip), 4));
        rms_cells[m].push_back(FormatNumber(id::RmsError(records[r].outputs[j], y[j], skip), 4));
      }
      if (e.role == "validation") validation_sum += id::FitPercent(records[r].outputs[lead], y[lead], skip), ++validation_count;
      if (bit_speed >= 0 && !g.outputs[bit_speed].channel.empty()) {
        const id::LimitCycleStats m = id::MeasureLimitCycle(records[r].outputs[bit_speed], e.data.sample_time,
                                                            g.stick_threshold, skip);
        const id::LimitCycleStats s = id::MeasureLimitCycle(y[bit_speed], e.data.sample_time, g.stick_threshold, skip);
        pe["limit_cycle_measured"] = LimitCycleJson(m);
        pe["limit_cycle_model"] = LimitCycleJson(s);
        cycles_table.push_back({l.label, e.name, FormatNumber(m.period_s, 4), FormatNumber(s.period_s, 4),
                                FormatNumber(m.stick_fraction, 3), FormatNumber(s.stick_fraction, 3), Rpm(m.mean_peak),
                                Rpm(s.mean_peak)});
      }
      per.push_back(pe);
      simulated[li].push_back(std::move(y));
    }
    for (const auto& c : fit_cells) row.insert(row.end(), c.begin(), c.end());
    for (const auto& c : rms_cells) row.insert(row.end(), c.begin(), c.end());
    table.push_back(row);
    const double mean_validation = validation_count > 0 ? validation_sum / validation_count : -INFINITY;
    headline.push_back({l.label, ToString(fit.status), mean_validation, fit.final_cost});
    if (mean_validation > best_validation || best_law < 0) best_validation = mean_validation, best_law = static_cast<int>(li);

    nlohmann::json params = nlohmann::json::array();
    const id::ParameterUncertainty& u = fit.uncertainty;
    for (size_t i = 0; i < ls.parameters.size(); ++i) {
      nlohmann::json pj = {{"name", ls.parameters[i].name}, {"unit", ls.parameters[i].unit},
                           {"meaning", ls.parameters[i].meaning}, {"value", fit.parameters[i]}, {"free", l.free[i]}};
      for (size_t k = 0; k < u.names.size(); ++k) {
        if (u.names[k] != ls.parameters[i].name) continue;
        pj["standard_deviation"] = u.standard_deviations[k];
        pj["interval95"] = {u.lower95[k], u.upper95[k]};
        std::string mc_cell = "-";
        if (mc) {
          pj["monte_carlo"] = {{"standard_deviation", mc->standard_deviation[k]},
                               {"interval95", {mc->lower95[k], mc->upper95[k]}},
                               {"mean", mc->mean[k]}};
          mc_cell = "[" + FormatNumber(mc->lower95[k], 4) + ", " + FormatNumber(mc->upper95[k], 4) + "]";
        }
        const std::string& unit = ls.parameters[i].unit;
        parameter_rows.push_back({l.label, ls.parameters[i].name + (unit.empty() ? "" : " [" + unit + "]"),
                                  FormatNumber(fit.parameters[i], 5), FormatNumber(u.standard_deviations[k], 3),
                                  "[" + FormatNumber(u.lower95[k], 4) + ", " + FormatNumber(u.upper95[k], 4) + "]",
                                  mc_cell});
      }
      params.push_back(pj);
    }
    nlohmann::json lj = {{"law", l.label},
                         {"model", ls.name},
                         {"status", ToString(fit.status)},
                         {"termination", fit.termination},
                         {"iterations", fit.iterations},
                         {"cost_weighted_sum_squares", fit.final_cost},
                         {"aic", aic},
                         {"residuals", n},
                         {"output_weights_per_si", fit.output_weights},
                         {"wall_time_s", fit.wall_s},
                         {"parameters", params},
                         {"uncertainty",
                          {{"names", u.names},
                           {"correlation", u.correlation},
                           {"covariance", u.covariance},
                           {"rank", u.rank},
                           {"condition", u.condition},
                           {"residual_variance", u.residual_variance},
                           {"warnings", u.warnings}}},
                         {"starts", nlohmann::json::array()},
                         {"monte_carlo_runs", mc ? mc->runs : 0},
                         {"monte_carlo_failed", mc ? mc->failed : 0},
                         {"experiments", per}};
    for (const id::GreyBoxStart& s : fit.starts) lj["starts"].push_back({{"start", s.start}, {"final_cost", s.final_cost}, {"status", s.status}});
    laws_json.push_back(lj);
    nlohmann::json mj = {{"name", ls.name},     {"type", "greybox"},
                         {"source", l.source},  {"parameters", params},
                         {"substeps", g.substeps}, {"sample_time_s", records.front().sample_time},
                         {"inputs", nlohmann::json::array()}, {"outputs", nlohmann::json::array()},
                         {"initial_state", nlohmann::json::array()}};
    for (size_t i = 0; i < ls.inputs.size(); ++i) {
      mj["inputs"].push_back({{"name", ls.inputs[i].name}, {"unit", ls.inputs[i].unit}, {"channel", g.inputs[i]}});
    }
    for (size_t j = 0; j < ls.outputs.size(); ++j) {
      mj["outputs"].push_back({{"name", ls.outputs[j].name}, {"unit", ls.outputs[j].unit}, {"channel", g.outputs[j].channel}});
    }
    // The first estimation record's initial state: where simulate starts the model by default.
    size_t first_estimation = 0;
    while (first_estimation + 1 < g.experiments.size() && g.experiments[first_estimation].role != "estimation") ++first_estimation;
    for (size_t i = 0; i < ls.states.size(); ++i) {
      mj["initial_state"].push_back({{"name", ls.states[i].name}, {"unit", ls.states[i].unit},
                                     {"value", states[li][first_estimation][i]}});
    }
    // The readable copies come from the source, as simulate checks them (greybox_model_json.h).
    mj.update(GreyBoxEntryCopies(l.source, ls, fit.parameters));
    if (ls.name == "hoist" || ls.name == "torsional" || ls.name == "drilling") {
      // The fitted rig as a simulate or tune job reads it: paste rig_override.toml into the job.
      std::string toml = "# The rig derrick identify fitted (" + g.name + ", the " + ls.name + " grey-box model): paste into a\n"
                         "# simulate or tune job, whose [rig] it replaces. Values in SI, to the last digit.\n"
                         "[rig]\npreset = \"" + g.rig_preset + "\"\npipes = " + FormatNumber(g.pipes, 17) +
                         "\n\n[rig.override]\n";
      for (size_t i = 0; i < ls.parameters.size(); ++i) {
        toml += ls.parameters[i].name + " = " + FormatNumber(fit.parameters[i], 17) + "  # " + ls.parameters[i].unit +
                (l.free[i] ? ", fitted" : ", as the job set it") + "\n";
      }
      WriteTextFileAtomically(dir.PathFor("rig_override.toml"), toml);
    }
    models_json.push_back(mj);
  }
  progress.Finish(std::to_string(g.laws.size()) + " laws");
  summary["laws"] = laws_json;
  summary["best_law"] = g.laws[best_law].label;

  report.Heading(2, "Every law, side by side (free run; best by mean validation fit: " +
                        g.laws[best_law].label + ")")
      .Table(headers, table);
  report.Paragraph("Fit % is MATLAB compare's 100·(1 − ‖y − ŷ‖/‖y − ȳ‖), RMS the root-mean-square error, after skip "
                   "(a whole estimation record, from its fitted initial state) or init_samples (a validation or split "
                   "record, whose fitted-kind initial states are estimated on them). Laws are ranked by the mean "
                   "validation fit of '" + sig.outputs[lead].name + "'. AIC = N·ln(cost/N) + 2·p over the estimation "
                   "residuals (p: the free parameters and fitted initial states).");
  report.Heading(2, "Parameters with their 95 % intervals (linearised: s²·(JᵀJ)⁻¹; Monte Carlo: " +
                        (g.monte_carlo > 0 ? std::to_string(g.monte_carlo) + " parametric-bootstrap refits)" : "not asked)"))
      .Table({"law", "parameter", "value", "standard deviation", "95 % interval", "Monte Carlo 95 %"}, parameter_rows);
  for (const nlohmann::json& lj : laws_json) {
    for (const auto& w : lj["uncertainty"]["warnings"]) report.Paragraph("**" + lj["law"].get<std::string>() + "**: " + w.get<std::string>());
  }
  if (!cycles_table.empty()) {
    report.Heading(2, "The stick-slip limit cycle, measured against model")
        .Table({"law", "experiment", "period measured [s]", "period model [s]", "stick fraction measured",
                "stick fraction model", "mean peak measured [rpm]", "mean peak model [rpm]"},
               cycles_table);
  }

  // Plots of the best law: the free run per experiment with its error, the hysteresis, the spikes.
  const size_t b = static_cast<size_t>(best_law);
  const std::string best = g.laws[b].label;
  std::vector<PlotFiles> plots;
  for (size_t r = 0; r < records.size(); ++r) {
    const GreyBoxExperiment& e = g.experiments[r];
    std::vector<Column> columns = {{"time", "s", e.data.index}};
    // The inputs as the model saw them (after preprocessing): what a simulate job replays.
    for (size_t i = 0; i < sig.inputs.size(); ++i) {
      if (!g.inputs[i].empty() || e.channels.count(sig.inputs[i].name)) {
        columns.push_back({"input_" + sig.inputs[i].name, sig.inputs[i].unit, records[r].inputs[i]});
      }
    }
    for (size_t li = 0; li < g.laws.size(); ++li) {
      if (simulated[li][r].empty()) continue;
      for (size_t j = 0; j < g.outputs.size(); ++j) {
        columns.push_back({"simulated_" + sig.outputs[j].name + "_" + g.laws[li].label, sig.outputs[j].unit,
                           simulated[li][r][j]});
      }
    }
    for (size_t j = 0; j < g.outputs.size(); ++j) {
      if (!g.outputs[j].channel.empty()) columns.push_back({"measured_" + sig.outputs[j].name, sig.outputs[j].unit, records[r].outputs[j]});
    }
    WriteCsv(dir.PathFor("greybox_" + e.name + ".csv"), columns);
    if (simulated[b][r].empty()) continue;
    const std::vector<double>& meas = records[r].outputs[lead];
    const std::vector<double>& sim = simulated[b][r][lead];
    std::vector<double> tm(meas.size()), ms(meas.size()), ss(meas.size()), err(meas.size());
    for (size_t k = 0; k < meas.size(); ++k) {
      tm[k] = e.data.index[k];
      ms[k] = meas[k] * display(lead);
      ss[k] = sim[k] * display(lead);
      err[k] = ms[k] - ss[k];
    }
    const int skip = pieces[r] == 1 ? g.skip : g.init_samples;
    PlotSpec ps;
    const std::string unit = display_unit(lead);
    ps.title = sig.outputs[lead].name + " on " + e.name + " (" + e.role + "), " + best + ": fit " +
               FormatFitPercent(id::FitPercent(meas, sim, skip)) + " %, RMS " +
               FormatNumber(id::RmsError(meas, sim, skip) * display(lead), 4) + " " + unit;
    ps.x_label = "time [s]";
    ps.y_label = sig.outputs[lead].name + " [" + unit + "]";
    ps.lower_label = "measured - model [" + unit + "]";
    ps.series.push_back({DataLabel(e.data), tm, ms});
    ps.series.push_back({"model (free run)", tm, ss});
    PlotSeries es{"error", tm, err};
    es.axis = PlotAxis::kLower;
    ps.series.push_back(es);
    plots.push_back(dir.Plot(ps, "greybox_" + sig.outputs[lead].name + "_" + e.name));
    if (lead == bit_speed && bit_torque >= 0 && !g.outputs[bit_torque].channel.empty()) {
      PlotSpec hs;
      hs.title = "Torque on bit against bit speed on " + e.name + ": measured and law " + best;
      hs.x_label = "bit speed [rpm]";
      hs.y_label = "torque on bit [N.m]";
      hs.series.push_back({DataLabel(e.data), ms, records[r].outputs[bit_torque], "points"});  // dots have no legend marker
      hs.series.push_back({"model", ss, simulated[b][r][bit_torque], "lines"});
      plots.push_back(dir.Plot(hs, "greybox_hysteresis_" + e.name));
    }
  }
  // The spike repair, once per record: the deepest glitch, raw against repaired (its area kept).
  for (const GreyBoxExperiment& e : g.experiments) {
    if (e.spikes.empty() || e.spikes[0].segments.empty()) continue;
    const io::SpikeRepairReport& sr = e.spikes[0];
    const io::SpikeSegment* deepest = &sr.segments[0];
    for (const io::SpikeSegment& s : sr.segments) {
      if (std::abs(s.extreme) > std::abs(deepest->extreme)) deepest = &s;
    }
    PlotSpec sp;
    sp.title = "Spike repair of " + sr.channel + ": " + std::to_string(sr.flagged_samples) + " samples in " +
               std::to_string(sr.segments.size()) + " glitches, " + std::to_string(sr.repaired_samples) +
               " refilled (area kept); the deepest glitch shown";
    sp.x_label = "time [s]";
    sp.y_label = sr.channel + " [rpm]";
    std::vector<double> raw(deepest->original.size()), fixed(deepest->repaired.size());
    for (size_t k = 0; k < raw.size(); ++k) raw[k] = deepest->original[k] * 30.0 / M_PI;
    for (size_t k = 0; k < fixed.size(); ++k) fixed[k] = deepest->repaired[k] * 30.0 / M_PI;
    sp.series.push_back({"raw", deepest->index, raw, "linespoints"});
    sp.series.push_back({"repaired (same area)", deepest->index, fixed, "linespoints"});
    plots.push_back(dir.Plot(sp, "spike_repair"));
    report.Paragraph("Spike repair of '" + sr.channel + "' on the whole record: " + std::to_string(sr.flagged_samples) +
                     " samples outside the physical range in " + std::to_string(sr.segments.size()) + " glitches, " +
                     std::to_string(sr.repaired_samples) + " samples refilled with their area kept (" +
                     std::to_string(sr.out_of_range) + " refills could not be kept in range).");
    break;
  }
  summary["plots"] = dir.plot_files();
  if (!plots.empty()) report.Heading(2, "Measured against the model (law " + best + ")");
  for (const PlotFiles& p : plots) report.Image(p.image(), p);
  WriteJson({{"derrick_models", models_json}, {"job_name", g.name}}, dir.PathFor("models.json"));
  AddClusterTraffic(summary);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick identify: " << g.name << " -> " << dir.final_dir().string() << "\n";
    std::vector<std::vector<std::string>> rows;
    for (const Headline& h : headline) {
      rows.push_back({h.law, h.status, FormatNumber(h.cost, 5),
                      std::isfinite(h.validation_fit) ? FormatNumber(h.validation_fit, 4) : "-"});
    }
    std::cout << TerminalTable({"law", "status", "cost", sig.outputs[lead].name + " fit %, validation mean"}, rows);
    std::cout << "  best by validation fit: " << g.laws[best_law].label << " (report.md)\n";
  }
  if (summary_out) *summary_out = summary;
  WarnUnconvergedFits(unconverged_fits);
  if (!all_ok) std::cerr << "derrick identify: " << g.name << ": a grey-box fit failed; see summary.json\n";
  return all_ok ? kExitOk : kExitJobFailed;
}

std::string GreyBoxHelp() {
  return "[greybox] (a grey-box job: a physical model fitted on simulation error)\n"
         "  model = \"torsional_rig\" (the string driven by the measured top speed; identification/torsional_rig_model.h),\n"
         "  | \"hoist\" (derrick's hoist, (3.1)-(3.19)) | \"torsional\" (top drive, n-element string and bit, the hook\n"
         "    speed an input, (3.43)-(3.62)) | \"drilling\" (both joined at the bit, 3.5): rig = \"prototype\" | \"field\",\n"
         "    pipes, elements (torsional, drilling), ideal_actuator; the [greybox.parameters] keys are rig parameters\n"
         "    ([rig.override]'s), the rest at the preset; inputs, outputs and states in\n"
         "    identification/rig_plant_greybox_model.h | \"expression\" ([greybox.equations],\n"
         "    [greybox.output_equations], [greybox.definitions] (named intermediate expressions, in order),\n"
         "    units = {...}: a model written in the job)\n"
         "  elements = 1 (string sections; > 1 adds string_inertia and the states twist1.., speed1..)\n"
         "  laws = [\"karnopp\", \"coulomb\", \"coulomb_viscous\", \"stribeck\"] (each fitted and compared)\n"
         "  scalings = [\"constant\", \"wob\"] (the friction levels constant, or proportional to the weight on bit;\n"
         "  every law is fitted with each)\n"
         "  substeps = 1, skip = 0, init_samples = 0, starts = 1, seed = 1, max_iterations = 100,\n"
         "  monte_carlo = 0 (parametric-bootstrap refits per law: percentile intervals beside the linearised ones),\n"
         "  stick_threshold = 0.1047 (rad/s, for the stick fraction), split = 0 (s: estimation records fitted as\n"
         "  windows of this length, each with its own fitted initial state; validation stays one free run)\n"
         "  inputs = {top_speed = \"channel\", wob = \"channel\"}, outputs = {bit_speed = \"channel\", bit_torque = ...},\n"
         "  noise = {bit_speed = 0.5, ...} (SI; default: each output weighted by 1/its standard deviation)\n"
         "  initial_state = {twist = \"fit\", bit_speed = \"data\" | number}, initial_state_bounds = {twist = {...}}\n"
         "  [[experiment]] states = {file, codes = [8, 9], min_samples = 100}: each run of rows in those rig\n"
         "    states (a code per row in file) is a record of its own (instead of segment)\n"
         "  [greybox.parameters] name = value (fixed) | {value} | {initial, lower, upper, scale}: inertia, stiffness,\n"
         "    damping, stick_band, static_excess, coulomb (N.m; with \"wob\": static_excess_per_wob, coulomb_per_wob, m),\n"
         "    decay (karnopp), stribeck_speed (stribeck), viscous\n";
}

}  // namespace derrick::app
