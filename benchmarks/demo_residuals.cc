// derrick's residuals of a tune job, for a side-by-side check against an independent implementation
// (benchmarks/scipy_demo, issue 12 item 5).
//
// Reads a tune job file (default examples/tune_vertical_cpid.toml), builds the residual model of
// its single scenario as `derrick tune` builds it (ReadTuneSpec, the start check, MakeTuningModel),
// evaluates it once in double at a parameter vector and writes
//   DIR/residuals.f64  the residuals r_k = √h·(ref − y)_k, raw little-endian float64 (or, with
//                      --text, residuals.txt: one %.17g number a line),
//   DIR/problem.json   the parameter rows (name, initial, lower, upper, scale), the vector the
//                      residuals were evaluated at, their count, Σr², and the wall time of the one
//                      evaluation.
//
//   build/release/benchmarks/demo_residuals [JOB.toml] [--out DIR] [--gains v1,v2,...] [--text]
//
// --gains takes one number per tuned parameter, in the job's parameter order (problem.json lists
// it); the default is the initial values. Exit 0 on success, 1 when the model cannot be evaluated
// at the given gains (a diverging loop), 2 for bad arguments or a bad job. It asserts nothing.

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/input_error.h"
#include "derrick/solvers/residual_model.h"
#include "job/job_table.h"
#include "tune/tune_outputs.h"
#include "tune/tune_spec.h"
#include "derrick/solvers/closed_loop_residual.h"

namespace {

constexpr int kExitOk = 0, kExitFailed = 1, kExitUsage = 2;

constexpr const char* kUsage = "usage: demo_residuals [JOB.toml] [--out DIR] [--gains v1,v2,...] [--text]\n";

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr, "demo_residuals: %s\n%s", why.c_str(), kUsage);
  std::exit(kExitUsage);
}

// Strict: every comma-separated field must be a whole finite number, so a typo is an error rather
// than a silent zero.
std::vector<double> ParseGains(const std::string& list) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = list.find(',', start);
    const std::string field = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(v)) {
      Usage("--gains: '" + field + "' is not a finite number");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void WriteFloat64LittleEndian(const std::filesystem::path& path, const std::vector<double>& values) {
  std::ofstream out(path, std::ios::binary);
  for (double v : values) {
    uint64_t bits = std::bit_cast<uint64_t>(v);
    if constexpr (std::endian::native == std::endian::big) bits = __builtin_bswap64(bits);
    char bytes[8];
    std::memcpy(bytes, &bits, 8);
    out.write(bytes, 8);
  }
  if (!out) throw derrick::InputError("cannot write " + path.string());
}

void WriteText(const std::filesystem::path& path, const std::vector<double>& values) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw derrick::InputError("cannot write " + path.string());
  for (double v : values) std::fprintf(f, "%.17g\n", v);
  if (std::fclose(f) != 0) throw derrick::InputError("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path job_path = std::filesystem::path(DERRICK_SOURCE_DIR) / "examples" / "tune_vertical_cpid.toml";
  std::filesystem::path out_dir = std::filesystem::path("out") / "demo_residuals";
  std::vector<double> gains;
  bool gains_given = false, text = false, job_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) Usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--out") out_dir = value();
    else if (a == "--gains") gains = ParseGains(value()), gains_given = true;
    else if (a == "--text") text = true;
    else if (a == "-h" || a == "--help") return std::printf("%s", kUsage), kExitOk;
    else if (!a.empty() && a[0] == '-') Usage("unknown option " + a);
    else if (job_given) Usage("one job file only");
    else job_path = a, job_given = true;
  }

  try {
    const derrick::app::JobFile job = derrick::app::JobFile::Load(job_path);
    const derrick::app::TuneSpec spec = derrick::app::ReadTuneSpec(job.root());
    job.CheckAllKeysUsed();
    // The benchmark compares one closed loop; a schedule or a robust set would be many models, and
    // the requirement tuners take responses, not these residuals.
    if (spec.scenarios.size() != 1 || !spec.schedule_pipes.empty() || spec.requirements.enabled) {
      Usage(job_path.string() + ": expected a least-squares tune job with exactly one scenario and no schedule");
    }
    const derrick::app::TuningScenario& scenario = spec.scenarios.front();
    // As BuildProblem does before the optimiser runs: a start that cannot be simulated is a bad job.
    derrick::app::SimulateInitialGains(spec, scenario, spec.scenario_where.front());
    const std::unique_ptr<derrick::solvers::ResidualModel> model = derrick::app::MakeTuningModel(spec.setup, scenario);

    std::vector<double> p;
    for (const auto& row : spec.parameters) p.push_back(row.initial);
    if (gains_given) {
      if (gains.size() != p.size()) {
        Usage("--gains: expected " + std::to_string(p.size()) + " numbers (one per tuned parameter), got " +
              std::to_string(gains.size()));
      }
      p = gains;
    }

    std::vector<double> r(model->num_residuals());
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = model->Evaluate(p.data(), r.data());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    double cost = 0.0;
    for (double v : r) cost += v * v;

    nlohmann::json rows = nlohmann::json::array();
    for (const auto& row : spec.parameters) {
      rows.push_back({{"name", row.name},
                      {"initial", row.initial},
                      {"lower", row.lower},
                      {"upper", row.upper},
                      {"scale", row.scale}});
    }
    std::filesystem::create_directories(out_dir);
    const std::string residuals_name = text ? "residuals.txt" : "residuals.f64";
    nlohmann::json j = {{"job", std::filesystem::absolute(job_path).string()},
                        {"job_name", spec.name},
                        {"scenario", scenario.name},
                        {"controller", spec.setup.controller.type},
                        {"preset", spec.setup.controller.preset},
                        {"parameters", rows},
                        {"evaluated_at", p},
                        {"evaluate_ok", ok},
                        {"num_residuals", model->num_residuals()},
                        {"residuals_file", residuals_name},
                        {"residuals_format", text ? "text %.17g, one per line" : "float64 little-endian"},
                        {"cost", ok ? nlohmann::json(cost) : nlohmann::json(nullptr)},
                        {"cost_meaning", "sum of r^2 = sampled ISE, (m/s)^2.s"},
                        {"dt", scenario.dt},
                        {"sample_time", scenario.sample_time},
                        {"duration", scenario.duration},
                        {"evaluation_wall_s", wall}};
    if (ok) {
      if (text) WriteText(out_dir / residuals_name, r);
      else WriteFloat64LittleEndian(out_dir / residuals_name, r);
    }
    std::ofstream(out_dir / "problem.json") << j.dump(2) << "\n";
    std::printf("demo_residuals: %s, %d residuals, sum r^2 = %.17g, %.4f s -> %s\n", spec.name.c_str(),
                model->num_residuals(), cost, wall, out_dir.string().c_str());
    if (!ok) {
      std::fprintf(stderr, "demo_residuals: the model cannot be evaluated at these gains (the loop diverges)\n");
      return kExitFailed;
    }
    return kExitOk;
  } catch (const derrick::InputError& e) {
    std::fprintf(stderr, "demo_residuals: %s\n", e.what());
    return kExitUsage;
  }
}
