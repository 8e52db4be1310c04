// WOB/RPM optimisation against (3.38), against NLopt's SLSQP, with the limits where they must bind,
// and with infeasible limits. Hessians of the second-order jets against differences of first-order Jets.

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

// Ceres's headers bring glog, whose CHECK macro Catch's must replace: include Ceres first.
#include <ceres/jet.h>

#include "derrick/model/rop_model.h"
#include "derrick/solvers/drilling_optimizer.h"
#include "derrick/solvers/second_order_jet.h"
#include "derrick/units/units.h"

#include <catch2/catch.hpp>

namespace derrick::solvers {
namespace {

DrillingProblem BitRunProblem() {
  DrillingProblem p;
  p.objective = DrillingObjective::kMinCostPerFoot;
  DrillingInterval iv;
  iv.coefficients.a = {1.2, 1e-4, 2e-4, 5e-5, 1.1, 0.6, 0.5, 0.4};
  iv.conditions.bit_diameter = 8.5 * units::kInch;
  iv.conditions.depth = 8000.0 * units::kFoot;
  p.intervals = {iv};
  p.normals.threshold_klb_in = 0.5;
  p.limits.max_wob = 80.0 * units::kKiloPoundForce;  // loose: the optimum is interior
  p.limits.max_rotary_speed = 400.0 * units::kRpm;
  return p;
}

TEST_CASE("Second-order jets: the Hessian of the bit-run cost equals differences of its Jet gradient",
          "[solvers][drilling][ad]") {
  const DrillingProblem p = BitRunProblem();
  const auto cost = [&](auto w, auto n) {
    using T = decltype(w);
    model::BitConditions<T> x{w, n};
    x.bit_diameter = p.intervals[0].conditions.bit_diameter;
    x.depth = p.intervals[0].conditions.depth;
    return model::CostPerMetre(p.costs, model::BitRunAt(p.intervals[0].coefficients, p.normals, p.wear, x));
  };
  const double w0 = 30.0 * units::kKiloPoundForce, n0 = 90.0 * units::kRpm;
  const auto h = cost(SecondOrderJet<2>::Variable(w0, 0), SecondOrderJet<2>::Variable(n0, 1));
  using J = ceres::Jet<double, 2>;
  const auto grad = [&](double w, double n) { return cost(J(w, 0), J(n, 1)).v; };
  const double dw = 1e-4 * w0, dn = 1e-4 * n0;
  const Eigen::Vector2d col_w = (grad(w0 + dw, n0) - grad(w0 - dw, n0)) / (2 * dw);
  const Eigen::Vector2d col_n = (grad(w0, n0 + dn) - grad(w0, n0 - dn)) / (2 * dn);
  CHECK(h.a == Approx(cost(w0, n0)).epsilon(1e-14));
  CHECK(h.g(0) == Approx(grad(w0, n0)(0)).epsilon(1e-12));
  CHECK(h.h(0, 0) == Approx(col_w(0)).epsilon(1e-6));
  CHECK(h.h(1, 0) == Approx(col_w(1)).epsilon(1e-6));
  CHECK(h.h(0, 1) == Approx(col_n(0)).epsilon(1e-6));
  CHECK(h.h(1, 1) == Approx(col_n(1)).epsilon(1e-6));
}

TEST_CASE("A stray ipopt.opt in the working directory does not change an optimisation", "[solvers][drilling]") {
  // Ipopt's Initialize() reads ./ipopt.opt; derrick's setup reads no options file (issue 14).
  const DrillingProblem p = BitRunProblem();
  const DrillingSolution clean = OptimizeDrilling(p);
  REQUIRE(clean.status == SolverStatus::kConverged);
  const std::filesystem::path here = std::filesystem::current_path();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("derrick_ipopt_opt_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ipopt.opt") << "max_iter 0\n";  // would stop every solve at its start
  std::filesystem::current_path(dir);
  DrillingSolution stray;
  try {
    stray = OptimizeDrilling(p);
  } catch (...) {
    std::filesystem::current_path(here);
    throw;
  }
  std::filesystem::current_path(here);
  std::filesystem::remove_all(dir);
  CHECK(stray.status == SolverStatus::kConverged);
  CHECK(stray.cost_per_metre == clean.cost_per_metre);
  CHECK(stray.iterations == clean.iterations);
}

TEST_CASE("Ipopt solves on several threads at once (a sweep's cases side by side) each give the one-thread answer",
          "[solvers][drilling]") {
  // Debian's Ipopt uses the sequential MUMPS, whose state is global: unserialised, concurrent
  // solves crashed in it about two runs in three (segfaults, "DEALLOCATE unallocated").
  const DrillingProblem p = BitRunProblem();
  const DrillingSolution alone = OptimizeDrilling(p);
  REQUIRE(alone.status == SolverStatus::kConverged);
  std::vector<DrillingSolution> side_by_side(8);
  {
    std::vector<std::thread> threads;
    for (DrillingSolution& s : side_by_side) threads.emplace_back([&] { s = OptimizeDrilling(p); });
    for (std::thread& t : threads) t.join();
  }
  for (const DrillingSolution& s : side_by_side) {
    CHECK(s.status == SolverStatus::kConverged);
    CHECK(s.cost_per_metre == alone.cost_per_metre);
    CHECK(s.iterations == alone.iterations);
  }
}

TEST_CASE("Ipopt's minimum cost per foot puts W/d at (3.38), and SLSQP agrees", "[solvers][drilling]") {
  const DrillingProblem p = BitRunProblem();
  const DrillingSolution ipopt = OptimizeDrilling(p);
  REQUIRE(ipopt.status == SolverStatus::kConverged);
  const double wd = ipopt.intervals[0].wob / units::kKiloPoundForce / 8.5;
  const double expected = model::OptimumWobPerDiameter(p.intervals[0].coefficients, p.wear.h1,
                                                       p.wear.max_wob_per_diameter, p.normals.threshold_klb_in);
  INFO("Ipopt: W/d = " << wd << " klb/in, N = " << ipopt.intervals[0].rotary_speed / units::kRpm << " rpm, "
                       << ipopt.cost_per_metre * units::kFoot << " $/ft; (3.38): " << expected);
  CHECK(wd == Approx(expected).epsilon(1e-7));
  CHECK(ipopt.intervals[0].active.empty());  // interior
  DrillingOptions slsqp;
  slsqp.method = DrillingMethod::kSlsqp;
  const DrillingSolution s = OptimizeDrilling(p, slsqp);
  REQUIRE(s.status == SolverStatus::kConverged);
  CHECK(s.intervals[0].wob == Approx(ipopt.intervals[0].wob).epsilon(1e-4));
  CHECK(s.intervals[0].rotary_speed == Approx(ipopt.intervals[0].rotary_speed).epsilon(1e-4));
  CHECK(s.cost_per_metre == Approx(ipopt.cost_per_metre).epsilon(1e-8));
}

TEST_CASE("Maximum ROP sits on the WOB and RPM limits, or on the torque limit when it binds", "[solvers][drilling]") {
  DrillingProblem p = BitRunProblem();
  p.objective = DrillingObjective::kMaxRop;
  p.limits.max_wob = 650.0 * units::kPoundForce * 40.0;  // 26 klb
  p.limits.max_rotary_speed = 220.0 * units::kRpm;
  p.wear.abrasiveness_h = 1e6;  // teeth that do not wear in 100 ft: only the limits bind
  const DrillingSolution free = OptimizeDrilling(p);
  REQUIRE(free.status == SolverStatus::kConverged);
  CHECK(free.intervals[0].wob == Approx(p.limits.max_wob).epsilon(1e-6));
  CHECK(free.intervals[0].rotary_speed == Approx(p.limits.max_rotary_speed).epsilon(1e-6));
  // A torque limit at 60 % of the unconstrained optimum's torque must bind.
  p.intervals[0].rock_stiffness = 2e8;
  const DrillingSolution unlimited = OptimizeDrilling(p);
  p.limits.max_torque = 0.6 * unlimited.intervals[0].torque;
  const DrillingSolution limited = OptimizeDrilling(p);
  REQUIRE(limited.status == SolverStatus::kConverged);
  INFO("torque " << limited.intervals[0].torque << " N.m, limit " << p.limits.max_torque);
  CHECK(limited.intervals[0].torque == Approx(p.limits.max_torque).epsilon(1e-6));
  CHECK(std::find(limited.intervals[0].active.begin(), limited.intervals[0].active.end(), "max_torque") !=
        limited.intervals[0].active.end());
  CHECK(limited.intervals[0].rop < unlimited.intervals[0].rop);
  DrillingOptions slsqp;
  slsqp.method = DrillingMethod::kSlsqp;
  const DrillingSolution s = OptimizeDrilling(p, slsqp);
  REQUIRE(s.status == SolverStatus::kConverged);
  CHECK(s.intervals[0].rop == Approx(limited.intervals[0].rop).epsilon(1e-5));
}

TEST_CASE("A bit run over intervals: wear-limited schedule, Ipopt and SLSQP agree", "[solvers][drilling]") {
  DrillingProblem p = BitRunProblem();
  p.objective = DrillingObjective::kMaxRop;
  p.limits.max_wob = 40.0 * units::kKiloPoundForce;
  p.limits.max_rotary_speed = 220.0 * units::kRpm;
  p.wear.abrasiveness_h = 8.0;  // a hard, abrasive formation: the teeth limit the run
  p.intervals.assign(10, p.intervals[0]);
  for (size_t i = 0; i < p.intervals.size(); ++i) {
    p.intervals[i].footage = 30.0;
    p.intervals[i].conditions.depth = (8000.0 + 100.0 * i) * units::kFoot;
    p.intervals[i].coefficients.a[0] = 1.2 - 0.03 * i;  // harder with depth
  }
  const DrillingSolution ipopt = OptimizeDrilling(p);
  REQUIRE(ipopt.status == SolverStatus::kConverged);
  INFO(ipopt.OneLine() << "; final wear " << ipopt.intervals.back().wear_end);
  CHECK(ipopt.intervals.back().wear_end == Approx(p.wear.final_wear).epsilon(1e-6));  // the bit is used up
  // Without the wear limit the optimum would be the WOB and RPM limits: here they back off.
  CHECK(ipopt.intervals.front().rotary_speed < p.limits.max_rotary_speed * (1 - 1e-3));
  DrillingOptions slsqp;
  slsqp.method = DrillingMethod::kSlsqp;
  const DrillingSolution s = OptimizeDrilling(p, slsqp);
  REQUIRE(s.status == SolverStatus::kConverged);
  CHECK(s.final_cost == Approx(ipopt.final_cost).epsilon(1e-6));
  for (size_t i = 0; i < p.intervals.size(); ++i) {
    CHECK(s.intervals[i].wob == Approx(ipopt.intervals[i].wob).epsilon(1e-3));
    CHECK(s.intervals[i].rotary_speed == Approx(ipopt.intervals[i].rotary_speed).epsilon(1e-3));
  }
}

TEST_CASE("The stick-slip safe region binds where it should, and impossible limits are infeasible",
          "[solvers][drilling]") {
  DrillingProblem p = BitRunProblem();
  const DrillingSolution free = OptimizeDrilling(p);
  REQUIRE(free.status == SolverStatus::kConverged);
  // Require 50 rpm more than the free optimum at every WOB.
  const double need = free.intervals[0].rotary_speed + 50.0 * units::kRpm;
  p.limits.stick_slip_wob = {0.0, 100.0 * units::kKiloPoundForce};
  p.limits.stick_slip_min_speed = {need, need};
  const DrillingSolution safe = OptimizeDrilling(p);
  REQUIRE(safe.status == SolverStatus::kConverged);
  CHECK(safe.intervals[0].rotary_speed == Approx(need).epsilon(1e-6));
  CHECK(safe.cost_per_metre > free.cost_per_metre);
  // A safe region above the RPM limit: no feasible point, reported as such.
  p.limits.max_rotary_speed = need - 10.0 * units::kRpm;
  const DrillingSolution none = OptimizeDrilling(p);
  CHECK(none.status == SolverStatus::kInfeasible);
  // Crossed bounds are infeasible before any solver runs.
  DrillingProblem crossed = BitRunProblem();
  crossed.limits.min_wob = 2.0 * crossed.limits.max_wob;
  CHECK(OptimizeDrilling(crossed).status == SolverStatus::kInfeasible);
}

}  // namespace
}  // namespace derrick::solvers
