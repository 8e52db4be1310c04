#include "tune/tune_job.h"

#include "tune/recorded_responses.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/least_squares_starts.h"
#include "support/number_format.h"
#include "support/output_directory.h"
#include "support/plot.h"
#include "support/progress.h"
#include "support/report.h"
#include "job/headline.h"
#include "job/job_summary.h"
#include "support/summary.h"
#include "tune/requirement_run.h"
#include "tune/rig_check.h"
#include "tune/tune_outputs.h"
#include "tune/tune_spec.h"
#include "job/resource_estimate.h"

namespace derrick::app {
namespace {

std::string PipesTag(double pipes) {
  std::ostringstream os;
  os << "p" << pipes;
  return os.str();
}

// The least-squares problem of the job: one gain set, or one per scheduled pipe count with every
// scenario repeated at each, plus the neighbour links. Each scenario's model records its Jacobian
// passes in a memo, so the outputs' "before" and "after" runs are the solver's own simulations of
// the start and the end point (each simulated once).
struct BuiltProblem {
  std::vector<TuningScenario> scenarios;  // one per residual block
  std::vector<std::string> where;         // its [[scenario]]'s place in the job
  std::vector<int> gain_set_of;
  std::vector<std::shared_ptr<ResponseMemo>> memos;
  std::vector<std::unique_ptr<solvers::ResidualModel>> models;
  solvers::LeastSquaresProblem problem;
};

BuiltProblem BuildProblem(const TuneSpec& spec) {
  BuiltProblem b;
  const bool scheduled = !spec.schedule_pipes.empty();
  const int sets = scheduled ? static_cast<int>(spec.schedule_pipes.size()) : 1;
  for (int g = 0; g < sets; ++g) {
    b.problem.parameter_sets.push_back({scheduled ? PipesTag(spec.schedule_pipes[g]) : std::string("gains"), spec.parameters});
    for (size_t i = 0; i < spec.scenarios.size(); ++i) {
      TuningScenario s = spec.scenarios[i];
      b.where.push_back(spec.scenario_where[i] + (scheduled ? " at [schedule] pipes = " + PipesTag(spec.schedule_pipes[g]) : ""));
      if (scheduled) {
        s.pipes = spec.schedule_pipes[g];
        s.name += "_" + PipesTag(s.pipes);
      }
      b.scenarios.push_back(s);
      b.gain_set_of.push_back(g);
    }
    if (g > 0) b.problem.links.push_back({g - 1, g, spec.smoothness});
  }
  for (size_t i = 0; i < b.scenarios.size(); ++i) {
    b.memos.push_back(std::make_shared<ResponseMemo>());
    b.models.push_back(MakeTuningModel(spec.setup, b.scenarios[i], b.memos.back()));
    b.problem.blocks.push_back({b.scenarios[i].name, b.models.back().get(), b.gain_set_of[i], b.scenarios[i].weight});
  }
  return b;
}

// The start must simulate: a controller the initial gains cannot build, or a loop that diverges
// with them, is a bad job (exit 2). The solver refuses such a start before its first step; the
// double simulation then says which scenario and why.
// With [solver] starts = N > 1, N − 1 more solves from points spread over the bounds follow, every
// gain set from the same point (solvers/least_squares_starts.h); the lowest end point is the result.
solvers::MultiStartResult Solve(const TuneSpec& spec, const BuiltProblem& built, const solvers::LeastSquaresOptions& o,
                                const std::function<void(int)>& on_start) {
  try {
    return solvers::SolveLeastSquaresFromStarts(built.problem, o, spec.starts, on_start);
  } catch (const InputError&) {
    for (size_t i = 0; i < built.scenarios.size(); ++i) SimulateInitialGains(spec, built.scenarios[i], built.where[i]);
    throw;
  }
}

// One run's cost against iteration: its accepted iterates, and the BOBYQA polish, when it lowered
// the cost, as a step of its own joined to the gradient method's last point.
std::vector<PlotSeries> CostSeries(const solvers::LeastSquaresResult& result, const std::string& label) {
  PlotSeries series{label, {}, {}, "linespoints"};
  for (const auto& h : result.history) {
    if (!h.step_accepted) continue;
    series.x.push_back(h.iteration);
    series.y.push_back(h.cost);
  }
  PlotSeries polish{label + ", after the BOBYQA polish (" + std::to_string(result.polish_evaluations) + " simulations)",
                    {}, {}, "linespoints"};
  if (result.polished && series.x.size() >= 2 && result.history.back().iteration > result.iterations) {
    const size_t last = series.x.size() - 1;
    polish.x = {series.x[last - 1], series.x[last]};
    polish.y = {series.y[last - 1], series.y[last]};
    series.x.pop_back();
    series.y.pop_back();
  }
  if (series.x.empty()) {
    // Ceres calls back only after a successful first evaluation; a run that failed there still
    // has its start.
    series.x.push_back(0);
    series.y.push_back(result.initial_cost > 0 ? result.initial_cost : result.block_costs_initial.front());
  }
  std::vector<PlotSeries> out{std::move(series)};
  if (!polish.x.empty()) out.push_back(std::move(polish));
  return out;
}

nlohmann::json StartsJson(const solvers::MultiStartResult& m) {
  nlohmann::json out = nlohmann::json::array();
  for (size_t k = 0; k < m.starts.size(); ++k) {
    const solvers::StartOutcome& r = m.starts[k];
    nlohmann::json j = {{"start", k}, {"from", k == 0 ? "the job's gains" : "spread (Halton)"}, {"initial", r.initial},
                        {"best", static_cast<int>(k) == m.best_start}};
    if (!r.solved) {
      j["note"] = r.note;
    } else {
      j["initial_cost"] = r.result.initial_cost;
      j["final_cost"] = r.result.final_cost;
      j["status"] = solvers::ToString(r.result.status);
      j["optimality_relative_per_scale"] = r.result.optimality;
      j["iterations"] = r.result.iterations;
      j["final"] = r.result.parameters.front();
    }
    out.push_back(j);
  }
  return out;
}

// Each scenario at the start and at the tuned values: the solver's recorded simulations where it
// made them, a double simulation otherwise (a start whose Jacobian could not be formed).
std::vector<BeforeAfter> ResponsesBeforeAfter(const TuneSpec& spec, const BuiltProblem& built,
                                              const solvers::LeastSquaresResult& result, int* reused) {
  const std::vector<double> initial = solvers::InitialValues(spec.parameters);
  std::vector<BeforeAfter> runs;
  *reused = 0;
  for (size_t i = 0; i < built.scenarios.size(); ++i) {
    BeforeAfter r;
    r.scenario = &built.scenarios[i];
    const std::vector<double>& tuned = result.parameters[built.gain_set_of[i]];
    std::optional<TuningResponse> before = built.memos[i]->Find(initial), after = built.memos[i]->Find(tuned);
    *reused += before.has_value() + after.has_value();
    r.before = before ? std::move(*before) : SimulateInitialGains(spec, built.scenarios[i], built.where[i]);
    r.after = after ? std::move(*after) : SimulateTuningResponse(spec.setup, built.scenarios[i], tuned);
    runs.push_back(std::move(r));
  }
  return runs;
}

nlohmann::json RunJson(const solvers::LeastSquaresResult& r, const solvers::LeastSquaresOptions& o) {
  nlohmann::json bounds = nlohmann::json::array();
  for (const solvers::ActiveBound& b : r.active_bounds) {
    bounds.push_back({{"gain_set", b.parameter_set},
                      {"parameter", b.name},
                      {"bound", b.upper ? "upper" : "lower"},
                      {"multiplier_relative_per_scale", b.multiplier},
                      {"multiplier_sign_consistent", b.consistent}});
  }
  nlohmann::json polish = nullptr;
  if (r.polished) {
    polish = {{"method", "bobyqa"}, {"initial_cost", r.polish_initial_cost}, {"simulations", r.polish_evaluations}};
  }
  return {{"method", r.method},
          {"polish", polish},
          {"status", solvers::ToString(r.status)},
          {"termination", r.termination},
          {"report", r.OneLine()},
          {"optimality_relative_per_scale", r.optimality},
          {"optimality_tolerance", r.optimality_tolerance},
          {"active_bounds", bounds},
          {"derivatives", solvers::ToString(o.derivatives)},
          {"linear_solver", solvers::ToString(o.linear_solver)},
          {"threads", o.threads},
          {"initial_cost", r.initial_cost},
          {"final_cost", r.final_cost},
          {"iterations", r.iterations},
          {"successful_steps", r.successful_steps},
          {"unsuccessful_steps", r.unsuccessful_steps},
          {"jacobian_evaluations", r.jacobian_evaluations},
          {"residual_evaluations", r.residual_evaluations},
          {"wall_time_s", r.wall_s},
          {"linear_solver_time_s", r.linear_solver_s},
          {"evaluation_time_s", r.evaluation_s}};
}

int RunLeastSquares(const TuneSpec& spec, const JobFile& job, const RunOptions& options,
                    const std::filesystem::path& out, const nlohmann::json& resources, nlohmann::json* summary_out) {
  BuiltProblem built = BuildProblem(spec);
  // A bad --out is refused now; the directory is made only once the solver has accepted the start,
  // so a bad job leaves nothing behind (not even the parent folder).
  OutputDirectory::Check(out, job.inputs());
  solvers::LeastSquaresOptions o = spec.options;
  o.threads = options.threads;
  o.distribute = true;  // under mpirun the scenarios are shared over the ranks (solvers/distributed.h)
  ProgressPrinter progress("tune " + spec.name, ProgressOptions{options.quiet});
  // A rejected trial step leaves the iterate where it was: say so, with the cost that stands.
  double standing = NAN;
  std::string start_label;
  o.on_iteration = [&](const solvers::IterationReport& r) {
    if (!progress.enabled()) return;
    if (r.step_accepted || !std::isfinite(standing)) standing = r.cost;
    progress.Update(start_label + "iteration " + std::to_string(r.iteration) + "  cost " + FormatNumber(standing, 6) +
                    (r.step_accepted ? "" : "  (step rejected: trial cost " + FormatNumber(r.cost, 4) + ")"));
  };
  const solvers::MultiStartResult solved = Solve(spec, built, o, [&](int k) {
    standing = NAN;
    if (spec.starts > 1) start_label = "start " + std::to_string(k + 1) + " of " + std::to_string(spec.starts) + ": ";
  });
  const solvers::LeastSquaresResult& result = solved.best;
  // The job's own start: what "before" means in every output, whichever start won.
  const double initial_cost = solved.starts.front().result.initial_cost;
  {
    // Under mpirun the recorded simulations are on the ranks that ran them.
    const std::vector<double> initial = solvers::InitialValues(spec.parameters);
    std::vector<std::vector<double>> start, end;
    for (int g : built.gain_set_of) {
      start.push_back(initial);
      end.push_back(result.parameters[g]);
    }
    GatherRecordedResponses(built.memos, start, end);
  }
  // Taken now: the linear-solver comparison below records into the same memos.
  int reused = 0;
  const std::vector<BeforeAfter> runs = ResponsesBeforeAfter(spec, built, result, &reused);
  OutputDirectory dir(out, job.inputs(), options.plots);
  progress.Finish(solvers::ToString(result.status) + ", cost " + FormatNumber(initial_cost, 4) + " -> " +
                  FormatNumber(result.final_cost, 4));

  nlohmann::json summary = NewJobSummary(spec.name, "tune", job);
  summary["description"] = spec.description;
  summary["loop"] = spec.setup.kind == LoopKind::kVertical ? "vertical" : "rotational";
  summary["controller"] = {{"type", spec.setup.controller.type}, {"preset", spec.setup.controller.preset}};
  if (spec.setup.identified()) {
    summary["plant"] = {{"type", "identified"}, {"model", spec.setup.identified_name}};
    if (spec.setup.identified_sampled) {
      summary["plant"]["form"] = "discrete, at its sample time (torque sampled and held, speed held between samples)";
      summary["plant"]["sample_time_s"] = spec.setup.identified_sample_time;
    } else {
      summary["plant"]["form"] = "continuous transfer function";
    }
  }
  summary["method"] = "least_squares";
  summary["objective"] = "sum over scenarios of weight * (ISE of the speed error + effort_weight * integral (u/u_max)^2 dt)";
  summary["parameter_table"] = spec.parameter_table;
  summary["solver"] = RunJson(result, o);
  if (spec.starts > 1) {
    // The solver's record above is the best start's run, but "before" is the job's own start.
    summary["solver"]["initial_cost"] = initial_cost;
    summary["solver"]["best_start"] = solved.best_start;
    summary["solver"]["all_starts_wall_time_s"] = solved.wall_s;
    summary["solver"]["starts"] = StartsJson(solved);
  }
  summary["resources"] = resources;
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : result.history) {
    history.push_back({{"iteration", h.iteration}, {"cost", h.cost}, {"elapsed_s", h.elapsed_s}, {"accepted", h.step_accepted}, {"optimality", h.optimality}});
  }
  summary["cost_history"] = history;

  std::vector<std::string> names;
  nlohmann::json parameter_sets = nlohmann::json::array();
  for (size_t g = 0; g < built.problem.parameter_sets.size(); ++g) {
    names.push_back(built.problem.parameter_sets[g].name);
    nlohmann::json set = {{"name", names.back()},
                          {"parameters", ParametersJson(built.problem.parameter_sets[g].parameters, result.parameters[g])}};
    if (!spec.schedule_pipes.empty()) set["pipes"] = spec.schedule_pipes[g];
    parameter_sets.push_back(set);
  }
  summary["gain_sets"] = parameter_sets;

  // The scheduled problem is the sparse one: time it against the other linear solver on the same
  // problem, from the same start (the table in the README).
  std::vector<std::vector<std::string>> comparison_rows;
  if (spec.compare_linear_solvers) {
    {
      ProgressPrinter cross("tune " + spec.name, ProgressOptions{options.quiet});
      cross.Finish("cross-check: the same problem with the other linear solver (the README's sparse-vs-dense table)...");
    }
    solvers::LeastSquaresOptions other = o;
    other.on_iteration = nullptr;
    other.linear_solver = o.linear_solver == solvers::LinearSolver::kSparseNormalCholesky
                              ? solvers::LinearSolver::kDenseQr
                              : solvers::LinearSolver::kSparseNormalCholesky;
    const solvers::LeastSquaresResult r2 = solvers::SolveLeastSquares(built.problem, other);
    // From the job's own start on both sides, whichever start won ([solver] starts).
    const solvers::LeastSquaresResult& r1 = solved.starts.front().result;
    summary["linear_solver_comparison"] = {RunJson(r1, o), RunJson(r2, other)};
    comparison_rows = {{solvers::ToString(o.linear_solver), std::to_string(r1.iterations), FormatNumber(r1.final_cost, 6),
                        FormatNumber(r1.linear_solver_s, 4), FormatNumber(r1.wall_s, 4)},
                       {solvers::ToString(other.linear_solver), std::to_string(r2.iterations), FormatNumber(r2.final_cost, 6),
                        FormatNumber(r2.linear_solver_s, 4), FormatNumber(r2.wall_s, 4)}};
  }

  ReportBuilder report;
  report.Heading(1, "tune: " + spec.name);
  if (!spec.description.empty()) report.Paragraph(spec.description);
  report.KeyValue({{"controller", spec.setup.controller.label + " (" + spec.setup.controller.type + "), " +
                                      std::to_string(spec.parameters.size()) + " parameters" +
                                      (spec.parameter_table.empty() ? "" : ", rows of " + spec.parameter_table)},
                   {"scenarios", std::to_string(built.scenarios.size()) + " residual blocks, " +
                                     std::to_string(built.problem.parameter_sets.size()) + " gain set(s)"},
                   {"solver", solvers::ToString(o.method) + ", " + solvers::ToString(o.derivatives) + ", " +
                                  solvers::ToString(o.linear_solver) + ", " + std::to_string(o.threads) + " thread(s)"},
                   {"result", solvers::ToString(result.status) + " after " + std::to_string(result.iterations) +
                                  " iterations (" + result.termination + ")"},
                   {"active bounds", std::to_string(result.active_bounds.size()) + " of " +
                                         std::to_string(spec.parameters.size() * built.problem.parameter_sets.size())},
                   {"cost", FormatNumber(initial_cost, 6) + " -> " + FormatNumber(result.final_cost, 6)},
                   {"wall time", FormatNumber(result.wall_s, 4) + " s" +
                                     (spec.starts > 1 ? " (the best start; all " + std::to_string(spec.starts) +
                                                            " starts " + FormatNumber(solved.wall_s, 4) + " s)"
                                                      : "")}});
  std::vector<std::vector<std::string>> prow;
  for (size_t g = 0; g < built.problem.parameter_sets.size(); ++g) {
    const auto& ps = built.problem.parameter_sets[g].parameters;
    for (size_t i = 0; i < ps.size(); ++i) {
      prow.push_back({names[g], ps[i].name, FormatNumber(ps[i].initial, 8), FormatNumber(result.parameters[g][i], 8),
                      FormatNumber(ps[i].lower, 8), FormatNumber(ps[i].upper, 8), FormatNumber(ps[i].scale, 4)});
    }
  }
  report.Heading(2, "Parameters").Table({"gain set", "name", "initial", "tuned", "lower", "upper", "scale"}, prow);
  if (spec.starts > 1) {
    std::vector<std::vector<std::string>> srow;
    for (size_t k = 0; k < solved.starts.size(); ++k) {
      const solvers::StartOutcome& r = solved.starts[k];
      std::string from;
      for (size_t i = 0; i < r.initial.size(); ++i) from += (i ? ", " : "") + FormatNumber(r.initial[i], 6);
      srow.push_back({std::to_string(k) + (static_cast<int>(k) == solved.best_start ? " (best)" : ""), from,
                      r.solved ? FormatNumber(r.result.initial_cost, 6) : "-",
                      r.solved ? FormatNumber(r.result.final_cost, 6) : "-",
                      r.solved ? solvers::ToString(r.result.status) + ", optimality " + FormatNumber(r.result.optimality, 3)
                               : r.note});
    }
    report.Heading(2, "Starts (start 0: the job's gains; then points spread over the bounds)")
        .Table({"start", "from", "initial cost", "final cost", "end"}, srow);
  }
  if (!comparison_rows.empty()) {
    report.Heading(2, "The same problem with both linear solvers (the schedule's Jacobian is sparse)")
        .Table({"linear solver", "iterations", "final cost", "linear solves [s]", "wall [s]"}, comparison_rows);
  }

  summary["solver"]["responses_reused_of"] = {reused, 2 * static_cast<int>(runs.size())};
  WriteBeforeAfter(spec, runs, dir, summary, report);
  WriteRigCheck(spec, runs, result.parameters.front(), dir, summary, report);

  PlotSpec cost;
  cost.title = "Cost against iteration (" + spec.name + ")";
  if (spec.starts > 1) {
    cost.title += ", " + std::to_string(spec.starts) + " starts, the best start " + std::to_string(solved.best_start);
  }
  cost.x_label = "iteration";
  cost.x_integer = true;
  cost.y_label = "cost = weighted ISE [(" + SpeedUnit(spec.setup.kind) + ")^2.s]";
  if (spec.starts <= 1) {
    cost.series = CostSeries(result, "accepted iterates");
  } else {
    // Every start's descent on one axis: the comparison a multi-start exists for.
    for (size_t k = 0; k < solved.starts.size(); ++k) {
      if (!solved.starts[k].solved) continue;
      const std::string label = "start " + std::to_string(k) + (static_cast<int>(k) == solved.best_start ? " (best)" : "");
      for (PlotSeries& series : CostSeries(solved.starts[k].result, label)) cost.series.push_back(std::move(series));
    }
  }
  // A log axis only when the cost falls by more than a decade; a few per cent would be a flat line.
  double lo = INFINITY, hi = 0.0;
  for (const PlotSeries& series : cost.series) {
    for (double y : series.y) lo = std::min(lo, y), hi = std::max(hi, y);
  }
  cost.log_y = lo > 0 && hi / lo > 10.0;
  const PlotFiles cost_plot = dir.Plot(cost, "cost");
  if (!cost_plot.files.empty()) report.Heading(2, "Convergence").Image(cost.title, cost_plot);
  if (!spec.schedule_pipes.empty()) {
    // The schedule itself: each tuned gain against the pipe count, as a ratio to its start so that
    // gains of different units and magnitudes share one scale, one panel per gain (on one frame
    // the four gains that stayed at their start lay on one another).
    PlotSpec gs;
    gs.title = "The gain schedule: each tuned gain over its initial value, against the pipe count";
    gs.x_label = "pipes";
    gs.y_label = "tuned / initial [1]";
    const std::vector<solvers::BoundedParameter>& ps0 = built.problem.parameter_sets.front().parameters;
    for (size_t i = 0; i < ps0.size(); ++i) {
      PlotSeries line{"", {}, {}, "linespoints"};
      line.panel = i;
      gs.panel_labels.push_back(ps0[i].name);
      for (size_t g = 0; g < result.parameters.size(); ++g) {
        const double initial = built.problem.parameter_sets[g].parameters[i].initial;
        line.x.push_back(spec.schedule_pipes[g]);
        line.y.push_back(initial != 0.0 ? result.parameters[g][i] / initial : NAN);
      }
      gs.series.push_back(std::move(line));
    }
    const PlotFiles schedule_plot = dir.Plot(gs, "schedule_gains");
    if (!schedule_plot.files.empty()) report.Heading(2, "Gain schedule").Image(gs.title, schedule_plot);
  }
  summary["plots"] = dir.plot_files();

  WriteTextFileAtomically(dir.PathFor("tuned.toml"), TunedToml(spec, names, result.parameters));
  AddClusterTraffic(summary);
  WriteJson(summary, dir.PathFor("summary.json"));
  WriteTextFileAtomically(dir.PathFor("report.md"), report.str());
  dir.Commit();
  if (!options.quiet) {
    std::cout << "derrick tune: " << spec.name << " -> " << dir.final_dir().string() << "\n" << TuneHeadline(summary);
  }
  if (summary_out) *summary_out = summary;
  if (result.status != solvers::SolverStatus::kConverged) {
    // Exit 1 always says why on stderr, --quiet or not (issue 13, item 7).
    if (!options.sweep_case) std::cerr << "derrick tune: " << spec.name << ": " << solvers::ToString(result.status) << " (" << result.termination
              << "), not converged; the best gains found are in " << (dir.final_dir() / "tuned.toml").string() << "\n";
  }
  return result.status == solvers::SolverStatus::kConverged ? kExitOk : kExitJobFailed;
}

}  // namespace

ResourceEstimate EstimateTuneResources(const TuneSpec& spec, int threads, const std::string& where) {
  ResourceEstimate e;
  e.steps_where = where;
  const double n = static_cast<double>(spec.parameters.size());
  const double sets = spec.schedule_pipes.empty() ? 1.0 : static_cast<double>(spec.schedule_pipes.size());
  const double passes = std::ceil(n / 4.0);  // Jet<4> passes of one Jacobian
  double residuals = 0, samples = 0, steps_per_evaluation = 0;
  for (const TuningScenario& s : spec.scenarios) {
    const double steps = s.duration / s.dt, rows = s.duration / s.sample_time + 1.0;
    residuals += sets * rows * (s.effort_weight > 0.0 ? 2.0 : 1.0);
    samples += sets * rows;
    steps_per_evaluation += sets * steps;
  }
  // Worst case: every iteration forms a Jacobian and tries a few steps (rejections, doublings),
  // then the polish's simulations, all once per start; requirement tuning simulates once per
  // evaluation of its optimiser.
  const double evaluations =
      spec.requirements.enabled
          ? static_cast<double>(spec.requirements.max_evaluations)
          : spec.starts * ((passes + 4.0) * (spec.options.max_iterations + 1.0) + spec.options.polish_evaluations);
  e.steps = steps_per_evaluation * evaluations * (spec.compare_linear_solvers ? 2.0 : 1.0);
  const bool dense = spec.options.linear_solver != solvers::LinearSolver::kSparseNormalCholesky || spec.compare_linear_solvers;
  e.Add("Jacobian", residuals * n * (dense ? sets : 1.0) * 8.0, where);
  e.Add("residuals and Jet passes", residuals * 8.0 * (1.0 + 5.0 * std::min<double>(threads, passes)), where);
  // Before/after responses (4 signals) and the solver's recorded ones (the start and 3 latest).
  e.Add("responses", samples * 4.0 * 8.0 * (2.0 + 4.0), where);
  return e;
}

int RunTuneJob(const JobFile& job, const RunOptions& options, nlohmann::json* summary) {
  const TuneSpec spec = ReadTuneSpec(job.root());
  const ResourceLimits limits = ReadResourceLimits(job.root(), options);
  job.CheckAllKeysUsed();
  // The scenarios' durations (over dt and sample_time) set the size: point at the longest one.
  std::string where = job.path().string();
  double longest = 0;
  for (const JobTable& s : job.root().TableArray("scenario")) {
    if (s.Has("duration") && s.Number("duration") > longest) longest = s.Number("duration"), where = s.Where("duration");
  }
  const ResourceEstimate estimate = EstimateTuneResources(spec, options.threads, where);
  CheckResources(estimate, limits, job.path().string());
  const nlohmann::json resources = ResourceJson(estimate, limits);
  const std::filesystem::path out = options.out_dir.empty() ? std::filesystem::path("out") / spec.name : options.out_dir;
  if (spec.requirements.enabled) return RunRequirementTuning(spec, job, options, out, resources, summary);
  return RunLeastSquares(spec, job, options, out, resources, summary);
}

}  // namespace derrick::app
