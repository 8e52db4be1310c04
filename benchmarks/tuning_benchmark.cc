// End-to-end benchmark of `derrick tune` (issue 4): the job files of examples/ run through the same
// code as the command line, with the solver's own wall time reported (outputs, plots and the
// before/after simulations are excluded).
//
//   CPID tune: the vertical CPID (8 gains) on the 2-s tripping scenario (200 000 RK4 steps per
//   simulation), examples/tune_vertical_cpid.toml, with automatic differentiation and with central
//   differences, on 1 and on 2 threads, with the default bounded LM; and with Ceres's LM
//   ([solver] method = "ceres_lm", the method before issue 12) for comparison.
//   Scheduled tune: examples/tune_scheduled_cpid.toml (16 operating points x 8 gains), with sparse
//   normal Cholesky (SuiteSparse CHOLMOD) and with dense QR on the same problem.
//
// Run: build/release/benchmarks/tuning_benchmark [--json tuning_benchmark.json] [--skip-schedule]
// It prints a table and writes JSON; it asserts nothing (DESIGN.md §7). Ratios are against the
// autodiff, 1-thread run of the same invocation.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "job/run_options.h"
#include "derrick/solvers/solver_logging.h"
#include "job/job_table.h"
#include "tune/tune_job.h"

namespace {

using derrick::app::JobFile;
using derrick::app::RunOptions;

std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos) {
    std::fprintf(stderr, "tuning_benchmark: '%s' not found in the job file\n", from.c_str());
    std::exit(2);
  }
  return text.replace(at, from.size(), to);
}

struct Run {
  std::string name;
  nlohmann::json solver;
};

Run Tune(const std::string& name, const std::string& job_text, const std::filesystem::path& job_path, int threads,
         const std::filesystem::path& scratch) {
  RunOptions o;
  o.threads = threads;
  o.quiet = true;
  o.out_dir = scratch / name;
  nlohmann::json summary;
  derrick::app::RunTuneJob(JobFile::Parse(job_text, job_path), o, &summary);
  std::filesystem::remove_all(o.out_dir);
  return {name, summary["solver"]};
}

}  // namespace

int main(int argc, char** argv) {
  derrick::solvers::QuietSolverLogging(argv[0]);
  std::string json_path = "tuning_benchmark.json";
  bool schedule = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) json_path = argv[++i];
    else if (a == "--skip-schedule") schedule = false;
  }
  const std::filesystem::path examples = std::filesystem::path(DERRICK_SOURCE_DIR) / "examples";
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() / "derrick_tuning_benchmark";
  std::filesystem::create_directories(scratch);

  const std::filesystem::path cpid_path = examples / "tune_vertical_cpid.toml";
  const std::string cpid = ReadText(cpid_path);
  const std::string numeric = Replace(cpid, "derivatives = \"autodiff\"", "derivatives = \"central_differences\"");
  std::vector<Run> runs;
  runs.push_back(Tune("cpid_autodiff_1_thread", cpid, cpid_path, 1, scratch));
  runs.push_back(Tune("cpid_autodiff_2_threads", cpid, cpid_path, 2, scratch));
  runs.push_back(Tune("cpid_central_differences_1_thread", numeric, cpid_path, 1, scratch));
  runs.push_back(Tune("cpid_central_differences_2_threads", numeric, cpid_path, 2, scratch));
  // The method before issue 12, on the same job: Ceres's LM with its steps projected on the box.
  const std::string ceres = cpid + "\n[solver]\nmethod = \"ceres_lm\"\n";
  runs.push_back(Tune("cpid_ceres_lm_autodiff_1_thread", ceres, cpid_path, 1, scratch));
  runs.push_back(Tune("cpid_ceres_lm_autodiff_2_threads", ceres, cpid_path, 2, scratch));

  nlohmann::json out;
  out["benchmark"] = "tuning_benchmark";
  const double base = runs.front().solver["wall_time_s"].get<double>();
  std::printf("%-38s %10s %6s %10s %12s %14s %10s %10s\n", "run", "wall [s]", "iter", "ratio", "cost before",
              "cost after", "status", "optimality");
  auto print = [&](const Run& r, double reference) {
    const double w = r.solver["wall_time_s"].get<double>();
    std::printf("%-38s %10.3f %6d %10.2f %12.5g %14.10g %10s %10.3g\n", r.name.c_str(), w,
                r.solver["iterations"].get<int>(), w / reference, r.solver["initial_cost"].get<double>(),
                r.solver["final_cost"].get<double>(), r.solver["status"].get<std::string>().c_str(),
                r.solver["optimality_relative_per_scale"].get<double>());
    out["runs"].push_back({{"name", r.name}, {"ratio_to_reference", w / reference}, {"solver", r.solver}});
  };
  for (const Run& r : runs) print(r, base);

  if (schedule) {
    // One invocation solves the scheduled problem with the sparse solver and again with dense QR.
    const std::filesystem::path path = examples / "tune_scheduled_cpid.toml";
    RunOptions o;
    o.threads = 2;
    o.quiet = true;
    o.out_dir = scratch / "scheduled";
    nlohmann::json summary;
    derrick::app::RunTuneJob(JobFile::Load(path), o, &summary);
    std::filesystem::remove_all(o.out_dir);
    const nlohmann::json& cmp = summary["linear_solver_comparison"];
    std::printf("\nscheduled CPID (16 operating points x 8 gains, 2 threads): linear solver time and total\n");
    const double sparse_ls = cmp[0]["linear_solver_time_s"].get<double>();
    for (const nlohmann::json& r : cmp) {
      std::printf("%-24s linear solver %8.3f s (%6.1f x sparse)  total %8.3f s  %d iterations  cost %.5g\n",
                  r["linear_solver"].get<std::string>().c_str(), r["linear_solver_time_s"].get<double>(),
                  r["linear_solver_time_s"].get<double>() / sparse_ls, r["wall_time_s"].get<double>(),
                  r["iterations"].get<int>(), r["final_cost"].get<double>());
    }
    out["scheduled"] = cmp;
  }
  std::ofstream(json_path) << out.dump(2) << "\n";
  std::printf("\nwrote %s\n", json_path.c_str());
  return 0;
}
