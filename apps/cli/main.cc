// The `derrick` command-line program: job files (TOML) → library calls → outputs (DESIGN.md §6).
// No modelling code here. Exit codes: 0 ok, 1 job failed, 2 bad input.

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli/run_options.h"
#include "derrick/input_error.h"
#include "job/job_table.h"
#include "simulate/simulate_job.h"
#include "simulate/simulate_spec.h"
#include "demo_job.h"  // generated: the embedded default job of `derrick demo`

namespace derrick::app {
namespace {

void AddCommonOptions(CLI::App* cmd, RunOptions& options) {
  cmd->add_option("--out", options.out_dir, "output folder (default out/<job name>/)");
  cmd->add_option("--threads", options.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_flag("--quiet", options.quiet, "no progress or summary on the terminal");
}

void PrintDemoFigures(const nlohmann::json& s, const RunOptions& options) {
  const nlohmann::json& c = s["cases"][0];
  const nlohmann::json& ss = c["stick_slip"];
  std::printf("derrick demo: thesis 9.1.2 stick-slip (field rig, 100 pipes, 2 sections)\n");
  std::printf("  reference                %8.2f rpm\n", ss["reference_rpm"].get<double>());
  std::printf("  hook-speed jump at        %8.3f s (bit speed reached 3 rpm)\n", c["switch_times_s"][0].get<double>());
  std::printf("  first stick at            %8.3f s\n", ss["first_stick_s"].get<double>());
  std::printf("  stick / transient / slip  %8.3f / %.3f / %.3f s, %d stick events\n", ss["stick_time_s"].get<double>(),
              ss["stick_slip_transient_time_s"].get<double>(), ss["slip_time_s"].get<double>(),
              ss["stick_events"].get<int>());
  std::printf("  max bit speed             %8.2f rpm = %.2f x reference (thesis: > 2.5 x)\n",
              ss["max_bit_speed_rpm"].get<double>(), ss["max_bit_speed_over_reference"].get<double>());
  std::printf("  rotary loop ISE           %8.4g (rad/s)^2.s\n", c["rotary_loop"]["ise"].get<double>());
  std::printf("  simulated %lld RK4 steps in %.3f s (%.3g steps/s)\n",
              static_cast<long long>(s["simulation"]["steps"].get<int64_t>()), c["wall_time_s"].get<double>(),
              c["steps_per_second"].get<double>());
  std::printf("  outputs: %s\n", (options.out_dir.empty() ? std::string("out/") + s["job_name"].get<std::string>()
                                                          : options.out_dir.string())
                                     .c_str());
}

int Main(int argc, char** argv) {
  CLI::App app{"derrick: models, tuning, identification, estimation and optimisation for drilling rigs"};
  app.require_subcommand(1);
  RunOptions options;

  CLI::App* demo = app.add_subcommand("demo", "run the main job on its embedded defaults (thesis 9.1.2 stick-slip)");
  AddCommonOptions(demo, options);

  std::string job_path;
  CLI::App* simulate = app.add_subcommand("simulate", "simulate a plant from a job file");
  simulate->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(simulate, options);
  simulate->footer(SimulateHelp());

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (demo->parsed()) {
      const JobFile job = JobFile::Parse(kDemoJobText, kDemoJobName);
      nlohmann::json summary;
      RunOptions quiet = options;
      quiet.quiet = true;
      const int code = RunSimulateJob(job, quiet, &summary);
      if (code == kExitOk) PrintDemoFigures(summary, options);
      return code;
    }
    if (simulate->parsed()) return RunSimulateJob(JobFile::Load(job_path), options);
  } catch (const InputError& e) {
    std::cerr << "derrick: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "derrick: job failed: " << e.what() << "\n";
    return kExitJobFailed;
  }
  return kExitBadInput;
}

}  // namespace
}  // namespace derrick::app

int main(int argc, char** argv) { return derrick::app::Main(argc, argv); }
