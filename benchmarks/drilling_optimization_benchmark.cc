// Benchmark of issue 7: Ipopt's solve time for a bit-run schedule of 1, 10, 100 and 1000 intervals
// (3 variables and 2 constraints per interval, banded Jacobian and Hessian), SLSQP's beside it where
// it is practical, and the time to fit the ROP models to the full Utah FORGE 58-32 log (skipped
// where ../shared/data is absent).
//
// Run: build/release/benchmarks/drilling_optimization_benchmark [--json FILE] [--slsqp-up-to 100]
// It prints a table and writes JSON; it asserts nothing (DESIGN.md §7).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "derrick/identification/rop_fit.h"
#include "derrick/io/csv_dataset.h"
#include "derrick/solvers/drilling_optimizer.h"
#include "derrick/solvers/solver_logging.h"
#include "derrick/units/units.h"

namespace {

namespace sv = derrick::solvers;
namespace id = derrick::identification;
namespace units = derrick::units;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A wear-limited run through a formation that hardens with depth, with a torque limit.
sv::DrillingProblem Schedule(int n) {
  sv::DrillingProblem p;
  p.objective = sv::DrillingObjective::kMaxRop;
  p.limits.max_wob = 40.0 * units::kKiloPoundForce;
  p.limits.max_rotary_speed = 220.0 * units::kRpm;
  p.limits.max_torque = 2.0e4;
  p.normals.threshold_klb_in = 0.5;
  p.wear.abrasiveness_h = 40.0;  // the teeth last the 1000 ft only if WOB and RPM back off
  const double total = 1000.0 * units::kFoot;
  for (int i = 0; i < n; ++i) {
    sv::DrillingInterval iv;
    iv.footage = total / n;
    iv.coefficients.a = {1.2 - 0.3 * i / n, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4};
    iv.conditions.depth = (8000.0 + 1000.0 * i / n) * units::kFoot;
    iv.conditions.bit_diameter = 8.5 * units::kInch;
    iv.rock_stiffness = 5e7;
    p.intervals.push_back(iv);
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  derrick::solvers::QuietSolverLogging(argv[0]);
  std::string json_path;
  int slsqp_up_to = 10;  // SLSQP is dense (O(n³) per iteration): 85 s at 100 intervals
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--json") json_path = argv[i + 1];
    if (std::string(argv[i]) == "--slsqp-up-to") slsqp_up_to = std::stoi(argv[i + 1]);
  }
  nlohmann::json out;
  std::printf("%10s %12s %10s %12s %10s %12s %12s\n", "intervals", "Ipopt [s]", "iterations", "status", "SLSQP [s]",
              "SLSQP", "|dobj|/obj");
  for (int n : {1, 10, 100, 1000}) {
    const sv::DrillingProblem p = Schedule(n);
    const auto t = Clock::now();
    const sv::DrillingSolution s = sv::OptimizeDrilling(p);
    const double ipopt_s = Seconds(t);
    nlohmann::json row = {{"intervals", n}, {"ipopt_s", ipopt_s}, {"ipopt_iterations", s.iterations},
                          {"status", sv::ToString(s.status)}, {"objective_s", s.final_cost}};
    double slsqp_s = -1, diff = -1;
    std::string slsqp_status = "-";
    if (n <= slsqp_up_to) {
      sv::DrillingOptions o;
      o.method = sv::DrillingMethod::kSlsqp;
      const auto t2 = Clock::now();
      const sv::DrillingSolution c = sv::OptimizeDrilling(p, o);
      slsqp_s = Seconds(t2);
      diff = std::abs(c.final_cost - s.final_cost) / s.final_cost;
      row["slsqp_s"] = slsqp_s;
      row["slsqp_status"] = slsqp_status = sv::ToString(c.status);
      row["relative_objective_difference"] = diff;
    }
    std::printf("%10d %12.4f %10d %12s %10.4f %12s %12.3e\n", n, ipopt_s, s.iterations, sv::ToString(s.status).c_str(),
                slsqp_s, slsqp_status.c_str(), diff);
    out["schedule"].push_back(row);
  }
  const std::filesystem::path forge = std::filesystem::path(DERRICK_SOURCE_DIR) / ".." / "shared" / "data" /
                                      "utah_forge_58-32" / "Well_58-32.csv";
  if (std::filesystem::exists(forge)) {
    derrick::io::CsvOptions o;
    o.column_units = {{"ROP(1 ft)", "ft/h"}, {"ROP(1 m)", "m/h"}};
    const derrick::io::Dataset d = derrick::io::ReadCsvDataset(forge, o);
    std::vector<id::RopSample> samples;
    const auto& depth = d.Find("Depth").values;
    const auto& wob = d.Find("weight on bit").values;
    const auto& rpm = d.Find("Rotary Speed").values;
    const auto& rop = d.Find("ROP").values;
    for (size_t k = 0; k < d.rows(); ++k) {
      // The example's off-bottom rule (docs/drilling_optimization.md), without the flow test.
      if (wob[k] < 2.0 * units::kKiloPoundForce || rpm[k] < 20.0 * units::kRpm || rop[k] < 2.0 * units::kFeetPerHour ||
          rop[k] > 400.0 * units::kFeetPerHour) {
        continue;
      }
      samples.push_back({depth[k], wob[k], rpm[k], rop[k]});
    }
    std::printf("\nFORGE 58-32, %zu rows after the off-bottom filter, one fit of the whole log:\n", samples.size());
    for (id::RopModelKind kind : {id::RopModelKind::kBourgoyneYoung, id::RopModelKind::kBingham, id::RopModelKind::kWarren}) {
      id::RopFitOptions fo;
      fo.bit_diameter = 8.75 * units::kInch;
      fo.loss = "cauchy";
      double best = 1e300;
      id::RopFitResult r;
      for (int rep = 0; rep < 3; ++rep) {
        const auto t = Clock::now();
        r = id::FitRopModel(kind, samples, fo);
        best = std::min(best, Seconds(t));
      }
      std::printf("  %-16s %8.4f s  (%d iterations)\n", id::ToString(kind).c_str(), best, r.iterations);
      out["forge_fit"].push_back({{"model", id::ToString(kind)}, {"samples", samples.size()}, {"fit_s", best},
                                  {"iterations", r.iterations}});
    }
  } else {
    std::printf("\nFORGE fit skipped: %s is absent\n", forge.string().c_str());
  }
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}
