// The `derrick` command-line program: job files (TOML) → library calls → outputs (DESIGN.md §6).
// No modelling code here. Exit codes: 0 ok, 1 job failed, 2 bad input.

#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <iostream>
#include <map>
#include <chrono>
#include <new>
#include <set>
#include <string>
#include <thread>
#include <algorithm>

#include <CLI/CLI.hpp>

#include "cluster/cluster.h"
#include "cluster/every_rank.h"
#include "cluster/launch.h"
#include "cluster/solver_transport.h"
#include "job/run_options.h"
#include "derrick/check.h"
#include "derrick/input_error.h"
#include "derrick/solvers/solver_logging.h"
#include "job/job_table.h"
#include "job/sweep.h"
#include "job/resource_estimate.h"
#include "support/interrupt_cleanup.h"
#include "simulate/simulate_job.h"
#include "job/simulate_spec.h"
#include "identify/identify_job.h"
#include "observers/observers_job.h"
#include "rop/fit_rop_job.h"
#include "rop/optimize_job.h"
#include "tune/tune_job.h"
#include "tune/tune_spec.h"
#include "demo_job.h"  // generated: the embedded default job of `derrick demo`

namespace derrick::app {
namespace {

// Under MPI every rank reads the same command line and job: bad input is said by rank 0 alone
// (each rank's copy interleaved with the others'); the other ranks exit with the same code.
bool SpeaksForTheRanks() { return cluster::Size() <= 1 || cluster::Rank() == 0; }

// A sweep's bad input under MPI, before the rank aborts the launch: rank 0 says it at once;
// another rank says it, with its rank, only if it is still running 2 s later. Where every rank
// read the same input, rank 0's abort has ended the launch by then, and the message is said once;
// where only this rank failed (a file missing on its node), it is not lost. (Outside a sweep the
// ranks end by MPI_Finalize, which waits for all of them, so a wait there would only delay the
// message: rank 0 alone says it.)
void SayBadInput(const std::string& message) {
  if (SpeaksForTheRanks()) {
    std::cerr << ("derrick: error: " + message + "\n");
    return;
  }
  std::this_thread::sleep_for(std::chrono::seconds(2));
  std::cerr << ("derrick: error (rank " + std::to_string(cluster::Rank()) + "): " + message + "\n");
}

void AddCommonOptions(CLI::App* cmd, RunOptions& options) {
  // An empty --out (--out "$UNSET") would quietly write to the default folder: refused (exit 2).
  cmd->add_option("--out", options.out_dir, "output folder (default out/<job name>/)")
      ->check(CLI::Validator(
          [](std::string& value) { return value.empty() ? std::string("expected a folder, got an empty string") : std::string(); },
          "FOLDER"));
  cmd->add_option("--threads", options.threads,
                  "worker threads (default: the machine's cores, " + std::to_string(options.threads) +
                      " here; results do not depend on it)")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--quiet", options.quiet, "no progress or summary on the terminal");
  cmd->add_option("--set", options.overrides,
                  "override a job key: --set simulation.duration=20 --set 'scenario.hook_speed_reference={type=\"step\", time=1, after=8, unit=\"ft/min\"}'; "
                  "a value that is no TOML value is a string (a path, relative to where you type it); repeatable")
      ->type_name("KEY=VALUE");
  cmd->add_option_function<std::string>(
         "--max-memory", [&options](const std::string& value) { options.max_memory_bytes = ParseMemorySize(value, "--max-memory"); },
         "refuse the job (exit 2) if its estimated memory exceeds this, e.g. 16GiB (default: the job's [resources] "
         "max_memory, else 8GiB)")
      ->type_name("SIZE");
  cmd->add_option("--max-steps", options.max_steps,
                  "refuse the job (exit 2) if its estimated integration steps exceed this (default: the job's "
                  "[resources] max_steps, else 1e11)")
      ->check(CLI::Validator(
          [](std::string& value) {
            // CLI::PositiveNumber's own message prints the whole double range.
            try {
              const double v = std::stod(value);
              return v > 0 && std::isfinite(v) ? std::string() : "'" + value + "' is not a positive number of steps";
            } catch (const std::exception&) {
              return "'" + value + "' is not a number";
            }
          },
          "", "steps"));
  cmd->add_option_function<std::string>(
         "--plots", [&options](const std::string& value) { options.plots = *ParsePlotFormats(value); },
         "image files of every figure: png (default), svg, all (png and svg) or none (no figures, no gnuplot "
         "run; summary.json and report.md then name no image)")
      ->type_name("png|svg|all|none")
      ->check(CLI::Validator(
          [](std::string& value) {
            return ParsePlotFormats(value) ? std::string()
                                           : "'" + value + "' is not one of png, svg, all, none";
          },
          "", "plot formats"));
}

JobFile WithOverrides(JobFile job, const RunOptions& options) {
  for (const std::string& s : options.overrides) job.Override(s);
  return job;
}

JobFile LoadJob(const std::string& path, const RunOptions& options) { return WithOverrides(JobFile::Load(path), options); }

int Main(int argc, char** argv) {
  CLI::App app{"derrick: models, tuning, identification, estimation and optimisation for drilling rigs"};
  // An option's error in the form of every other error (CLI11's own had no "derrick: error:").
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "derrick: error: " + std::string(e.what()) + "\nRun with --help for more information.\n";
  });
  app.require_subcommand(1);
  RunOptions options;
  // Every core by default: a user who asks for nothing gets the machine's speed (the library's
  // RunOptions keep 1, for tests and embedders).
  options.threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 256u));

  CLI::App* demo = app.add_subcommand("demo", "run the main job on its embedded defaults (tune the vertical CPID)");
  AddCommonOptions(demo, options);

  std::string job_path;
  CLI::App* simulate = app.add_subcommand("simulate", "simulate a plant from a job file");
  simulate->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(simulate, options);
  simulate->footer(SimulateHelp() + "\n" + SweepHelp());

  CLI::App* identify = app.add_subcommand(
      "identify", "fit transfer-function and block-oriented models to logs (default: the prototype logs of 10.4.2)");
  identify->add_option("job", job_path, "job file (TOML); none: the embedded prototype job");
  AddCommonOptions(identify, options);
  identify->footer(IdentifyHelp() + "\n" + SweepHelp());

  CLI::App* observers = app.add_subcommand(
      "observers", "benchmark bit-speed, rock-stiffness and torque-on-bit estimators against observer order (9.3)");
  observers->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(observers, options);
  observers->footer(ObserversHelp() + "\n" + SweepHelp());

  CLI::App* fit_rop = app.add_subcommand("fit-rop", "fit Bourgoyne-Young, Bingham and Warren ROP models to a drilling log");
  fit_rop->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(fit_rop, options);
  fit_rop->footer(FitRopHelp() + "\n" + SweepHelp());

  CLI::App* optimize = app.add_subcommand("optimize", "optimise WOB and rotary speed within the rig's limits (Ipopt)");
  optimize->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(optimize, options);
  optimize->footer(OptimizeHelp() + "\n" + SweepHelp());

  CLI::App* tune = app.add_subcommand("tune", "tune a controller offline against the rig model");
  tune->add_option("job", job_path, "job file (TOML)")->required();
  AddCommonOptions(tune, options);
  tune->footer(TuneHelp() + "\n" + SweepHelp());

  cluster::LaunchRequest launch_request;
  CLI::App* launch = app.add_subcommand(
      "launch", "run a subcommand on MPI ranks (mpirun, or srun in a Slurm allocation), with derrick's exit codes");
  launch->add_option("-n,--ranks", launch_request.ranks, "number of ranks (processes)")->required()->check(CLI::Range(1, 1 << 20));
  launch->add_option("--launcher", launch_request.launcher, "auto (srun inside a Slurm allocation, else mpirun), mpirun or srun")
      ->check(CLI::IsMember({"auto", "mpirun", "srun"}));
  launch->add_option("--launcher-option", launch_request.launcher_options,
                     "an option for the launcher, repeatable, written with '=': --launcher-option=--oversubscribe "
                     "--launcher-option=--hostfile --launcher-option=hosts")
      ->allow_extra_args(false)
      ->type_name("OPTION");
  // Everything from the subcommand on is the job's command line, taken as it is.
  launch->prefix_command();
  launch->footer(
      "Usage: derrick launch --ranks N [--launcher auto|mpirun|srun] [--launcher-option=OPT]... SUBCOMMAND ARGS...\n"
      "Runs `mpirun -n N derrick SUBCOMMAND ARGS...` (as root with --allow-run-as-root), or srun inside a Slurm\n"
      "allocation, and waits for it. What the ranks share is in docs/cluster.md; the answers are those of the run\n"
      "without MPI, bit for bit. Exit codes:\n"
      "  0  every rank finished; rank 0 wrote the output folder\n"
      "  1  the job failed on a rank, or a rank died (killed, out of memory, a node lost): the whole run is\n"
      "     ended and nothing is written. A plain mpirun would say 128 + the signal; derrick says what happened.\n"
      "  2  bad input (every rank refuses the job; rank 0 says why, once)\n"
      "Example: derrick launch --ranks 4 tune examples/tune_robust_cpid.toml --out out/robust");

  // CLI11 answers an unknown first word with "A subcommand is required": say what was wrong.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    bool known = false;
    std::string names;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == word;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      if (SpeaksForTheRanks()) {
        std::cerr << "derrick: error: unknown subcommand '" << word << "'; expected one of " << names << "\n";
      }
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11's "At Most 1 required but received 2" does not say which option: the repeated one
    // of the options that take one value (not a flag, not --set or --launcher-option) is named.
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && std::string(e.what()).find("At Most") != std::string::npos) {
      std::set<std::string> one_value;
      std::vector<const CLI::App*> apps{&app};
      for (const CLI::App* sub : app.get_subcommands({})) apps.push_back(sub);
      for (const CLI::App* a : apps) {
        for (const CLI::Option* opt : a->get_options()) {
          if (opt->get_type_size() == 0 || opt->get_items_expected_max() != 1) continue;
          for (const std::string& name : opt->get_lnames()) one_value.insert("--" + name);
        }
      }
      std::map<std::string, int> seen;
      for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--") break;
        arg = arg.substr(0, arg.find('='));
        if (!one_value.count(arg) || ++seen[arg] != 2) continue;
        if (SpeaksForTheRanks()) std::cerr << "derrick: error: " << arg << " is given twice; it takes one value: give it once\n";
        return kExitBadInput;
      }
    }
    if (!SpeaksForTheRanks()) return e.get_exit_code() == 0 ? kExitOk : kExitBadInput;
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  } catch (const InputError& e) {  // an option's own parser (--max-memory)
    if (SpeaksForTheRanks()) std::cerr << "derrick: error: " << e.what() << "\n";
    return kExitBadInput;
  }

  try {
    if (launch->parsed()) {
      launch_request.command = launch->remaining();
      return cluster::RunLaunch(launch_request);
    }
    if (demo->parsed()) {
      if (cluster::Size() > 1 && cluster::Rank() != 0) return kExitOk;  // one demo, on rank 0
      const JobFile job = WithOverrides(JobFile::Parse(kDemoJobText, kDemoJobName), options);
      // The tune job's own headline follows: status, gains, the scenario's metrics before and after.
      if (!options.quiet) {
        std::printf("derrick demo: tune the vertical CPID (Appendix B, 8 gains) on the field-rig tripping scenario,\n"
                    "  least squares with exact derivatives through the simulation (examples/tune_vertical_cpid.toml)\n");
      }
      return RunTuneJob(job, options);
    }
    // A job with [sweep] runs as many cases of its subcommand (job/sweep.h).
    auto dispatch = [&](const char* name, const JobRunner& run, const JobFile& job) -> int {
      if (HasSweep(job) && cluster::Size() > 1) {
        // A rank that fails while the others wait for its messages would leave them waiting for
        // ever: any failure ends the whole launch, with its code (nothing is written: rank 0
        // writes only at the end).
        try {
          return RunSweep(job, name, run, options);
        } catch (const InputError& e) {
          // One write per message: the ranks' messages went out piece by piece and interleaved.
          SayBadInput(e.what());
          cluster::Abort(kExitBadInput);
        } catch (const std::exception& e) {
          std::cerr << ("derrick: job failed (rank " + std::to_string(cluster::Rank()) + "): " + e.what() + "\n");
          cluster::Abort(kExitJobFailed);
        }
      }
      if (HasSweep(job)) return RunSweep(job, name, run, options);
      // Under mpirun, tune, identify and fit-rop share their least-squares solves (scenarios,
      // experiments, starts, windows) over the ranks: every rank runs the job, only rank 0 writes.
      if (cluster::Size() > 1 && cluster::SharesSolves(name, job)) return cluster::RunOnEveryRank(job, run, options);
      // The other jobs have nothing to share without a [sweep]: rank 0 runs them, the others wait.
      if (cluster::Size() > 1 && cluster::Rank() != 0) return kExitOk;
      if (cluster::Size() > 1 && !options.quiet) {
        std::cerr << "derrick: " << cluster::Size() << " MPI ranks, but only a [sweep] is shared out: rank 0 runs this job\n";
      }
      return run(job, options, nullptr);
    };
    if (simulate->parsed()) return dispatch("simulate", RunSimulateJob, LoadJob(job_path, options));
    if (tune->parsed()) return dispatch("tune", RunTuneJob, LoadJob(job_path, options));
    if (observers->parsed()) return dispatch("observers", RunObserversJob, LoadJob(job_path, options));
    if (fit_rop->parsed()) return dispatch("fit-rop", RunFitRopJob, LoadJob(job_path, options));
    if (optimize->parsed()) return dispatch("optimize", RunOptimizeJob, LoadJob(job_path, options));
    if (identify->parsed()) {
      return dispatch("identify", RunIdentifyJob,
                      job_path.empty() ? WithOverrides(JobFile::Parse(kIdentifyJobText, kIdentifyJobName), options)
                                       : LoadJob(job_path, options));
    }
  } catch (const InputError& e) {
    if (SpeaksForTheRanks()) std::cerr << ("derrick: error: " + std::string(e.what()) + "\n");
    return kExitBadInput;
  } catch (const InternalError& e) {
    // A broken contract between derrick's own parts (derrick/check.h): not the job's fault, so not
    // exit 2, which tells the user to fix the input.
    std::cerr << "derrick: " << e.what()
              << "\nThis is a bug in derrick, not in the job; please report it with the job file.\n";
    return kExitJobFailed;
  } catch (const std::bad_alloc&) {
    // Past the resource estimate (a raised --max-memory, or an estimate short of the truth): the
    // machine's memory, said as such rather than as "std::bad_alloc".
    std::cerr << "derrick: job failed: out of memory: the machine could not give the job the memory it asked for "
                 "(the job's estimate is held to --max-memory, default 8 GiB: the limit was raised, or the "
                 "estimate fell short). Nothing was written.\n";
    return kExitJobFailed;
  } catch (const std::exception& e) {
    std::cerr << "derrick: job failed: " << e.what() << "\n";
    return kExitJobFailed;
  }
  return kExitBadInput;
}

}  // namespace
}  // namespace derrick::app

int main(int argc, char** argv) {
  derrick::app::InstallInterruptCleanup();  // first: every later thread inherits its signal mask
  std::optional<derrick::cluster::Session> cluster;  // MPI, when started by mpirun or srun
  try {
    cluster.emplace(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "derrick: cannot start MPI: " << e.what() << "\n";
    return derrick::app::kExitJobFailed;
  }
  derrick::app::SayStops(derrick::cluster::Rank() == 0);  // under MPI, rank 0 says a stop once
  derrick::cluster::InstallSolverTransport();  // the solves that tune, identify and fit-rop share
  derrick::solvers::QuietSolverLogging(argv[0]);
  return derrick::app::Main(argc, argv);
}
