#include "tune/requirement_run.h"

#include <cmath>
#include <iostream>

#include "derrick/check.h"
#include "derrick/solvers/requirement_tuner.h"
#include "derrick/solvers/step_info.h"
#include "support/number_format.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/headline.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "tune/rig_check.h"
#include "tune/tune_outputs.h"

namespace derrick::app {
namespace {

nlohmann::json StepInfoJson(const solvers::StepInfo& s) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json("inf"); };
  return {{"rise_time_s", num(s.rise_time)},
          {"settling_time_s", num(s.settling_time)},
          {"overshoot_fraction", s.overshoot},
          {"steady_state_error_fraction", s.steady_state_error},
          {"peak", s.peak},
          {"final_value", s.final_value}};
}

}  // namespace

int RunRequirementTuning(const TuneSpec& spec, const JobFile& job, const RunOptions& options,
                         const std::filesystem::path& out, const nlohmann::json& resources, nlohmann::json* summary_out) {
  const TuningScenario& scenario = spec.scenarios.front();
  TuningResponse before = SimulateInitialGains(spec, scenario, spec.scenario_where.front());
  const std::unique_ptr<solvers::ResidualModel> response = MakeResponseModel(spec.setup, scenario);
  solvers::RequirementProblem problem;
  problem.parameters = spec.parameters;
  problem.response = response.get();
  problem.sample_time = scenario.sample_time;
  problem.step_time = spec.requirements.step_time;
  // The step the requirements are about: from the reference before the step to its final value.
  const sim::Signal& reference = solvers::ChannelOf(scenario, solvers::ReferenceChannel(spec.setup.kind));
  problem.target = reference(scenario.duration) - reference(0.0);
  DERRICK_CHECK(problem.target != 0.0, "the tune spec refuses a requirement scenario whose reference does not step");
  problem.requirements = spec.requirements.Bounds();
  solvers::ValidateStepRequirements(problem.requirements, "[requirements]");
  OutputDirectory dir(out, job.inputs(), options.plots);

  solvers::RequirementOptions o;
  o.method = solvers::ParseRequirementMethod(spec.requirements.algorithm);
  o.max_evaluations = spec.requirements.max_evaluations;
  o.seed = static_cast<unsigned>(spec.requirements.seed);
  o.threads = options.threads;
  // No wall-clock stop: it would make the result depend on the machine (a sanitizer build is 20
  // times slower); max_evaluations bounds the run.
  o.max_seconds = 1e9;
  ProgressPrinter progress("tune " + spec.name, ProgressOptions{options.quiet});
  o.on_evaluation = [&](int evaluation, double objective, double violation) {
    progress.Update("evaluation " + std::to_string(evaluation) + "  ISE/ISE0 " + FormatNumber(objective, 4) +
                    "  worst violation " + FormatNumber(violation, 3));
  };
  const solvers::RequirementResult result = solvers::SolveRequirements(problem, o);
  progress.Finish(solvers::ToString(result.status));

  nlohmann::json summary = NewJobSummary(spec.name, "tune", job);
  summary["resources"] = resources;
  summary["description"] = spec.description;
  summary["loop"] = spec.setup.kind == LoopKind::kVertical ? "vertical" : "rotational";
  summary["controller"] = {{"type", spec.setup.controller.type}, {"preset", spec.setup.controller.preset}};
  summary["method"] = "requirements";
  summary["parameter_table"] = spec.parameter_table;
  summary["solver"] = {{"algorithm", solvers::ToString(o.method)},
                       {"status", solvers::ToString(result.status)},
                       {"termination", result.termination},
                       {"evaluations", result.evaluations},
                       {"wall_time_s", result.wall_s},
                       {"initial_cost", result.initial_cost},
                       {"final_cost", result.final_cost}};
  nlohmann::json checks = nlohmann::json::array();
  std::vector<std::vector<std::string>> rows;
  for (const solvers::RequirementCheck& c : result.checks) {
    checks.push_back({{"name", c.name}, {"value", c.value}, {"bound", c.bound}, {"met", c.met}});
    rows.push_back({c.name, FormatNumber(c.value, 5), FormatNumber(c.bound, 5), c.met ? "met" : "NOT met"});
  }
  summary["requirements"] = {{"met", result.met},
                             {"checks", checks},
                             {"step_info_before", StepInfoJson(result.initial)},
                             {"step_info_after", StepInfoJson(result.final)},
                             {"target_step", problem.target},
                             {"step_time_s", problem.step_time}};
  summary["gain_sets"] = nlohmann::json::array(
      {{{"name", "gains"}, {"parameters", ParametersJson(spec.parameters, result.parameters)}}});

  ReportBuilder report;
  report.Heading(1, "tune: " + spec.name);
  if (!spec.description.empty()) report.Paragraph(spec.description);
  report.KeyValue({{"controller", spec.setup.controller.label + " (" + spec.setup.controller.type + "), " +
                                      std::to_string(spec.parameters.size()) + " parameters"},
                   {"method", "step-response requirements, " + solvers::ToString(o.method)},
                   {"result", solvers::ToString(result.status) + " (" + result.termination + ")"},
                   {"evaluations", std::to_string(result.evaluations) + " in " + FormatNumber(result.wall_s, 4) + " s"}});
  report.Heading(2, "Requirements (checked on a separate simulation)").Table({"requirement", "value", "bound", ""}, rows);
  std::vector<std::vector<std::string>> prow;
  for (size_t i = 0; i < spec.parameters.size(); ++i) {
    const auto& p = spec.parameters[i];
    prow.push_back({p.name, FormatNumber(p.initial, 8), FormatNumber(result.parameters[i], 8), FormatNumber(p.lower, 8),
                    FormatNumber(p.upper, 8)});
  }
  report.Heading(2, "Parameters").Table({"name", "initial", "tuned", "lower", "upper"}, prow);

  const std::vector<TuningScenario> scenarios = {scenario};
  std::vector<TuningResponse> start;
  start.push_back(std::move(before));
  const std::vector<BeforeAfter> runs = SimulateAfter(spec, scenarios, {0}, std::move(start), {result.parameters});
  WriteBeforeAfter(spec, runs, dir, summary, report);
  WriteRigCheck(spec, runs, result.parameters, dir, summary, report);
  WriteTextFileAtomically(dir.PathFor("tuned.toml"), TunedToml(spec, {"gains"}, {result.parameters}));
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick tune: " << spec.name << " -> " << dir.final_dir().string() << "\n" << TuneHeadline(summary);
  }
  if (summary_out) *summary_out = summary;
  if (!result.met) {
    if (!options.sweep_case) std::cerr << "derrick tune: " << spec.name << ": requirements not met (" << solvers::ToString(result.status) << ": " << result.termination
              << "); see " << (dir.final_dir() / "report.md").string() << "\n";
  }
  return result.met ? kExitOk : kExitJobFailed;
}

}  // namespace derrick::app
