// derrick::solvers through its installed headers and library only: the bounded least-squares
// engine on a two-parameter exponential fit, once with the optimum inside the box and once with it
// outside, where the fit must end on the bound. The data are exact, so the unbounded fit must
// reach the generating parameters; the bounded optimum is checked against its closed form.
#include <cmath>
#include <cstdio>
#include <vector>

#include <derrick/solvers/least_squares.h>
#include <derrick/solvers/residual_model.h>

#include "check.h"

using consumer::Check;
namespace solvers = derrick::solvers;

namespace {

// r_i = a·exp(−b·t_i) − y_i, p = [a, b].
struct Decay {
  std::vector<double> t, y;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    using std::exp;  // ceres::exp for the Jet, by ADL
    for (size_t i = 0; i < t.size(); ++i) r[i] = p[0] * exp(-p[1] * t[i]) - y[i];
    return true;
  }
};

solvers::LeastSquaresResult Fit(const solvers::ResidualModel& model, double b_upper) {
  solvers::LeastSquaresProblem problem;
  problem.parameter_sets.push_back({"decay", {{"a", 1.0, 0.0, 10.0, 1.0}, {"b", 0.1, 0.0, b_upper, 0.1}}});
  problem.blocks.push_back({"data", &model, 0, 1.0});
  return solvers::SolveLeastSquares(problem, {});
}

}  // namespace

int main() {
  constexpr double kA = 2.0, kB = 0.5;
  Decay decay;
  for (int i = 0; i < 20; ++i) {
    decay.t.push_back(0.2 * i);
    decay.y.push_back(kA * std::exp(-kB * decay.t.back()));
  }
  const int n = static_cast<int>(decay.t.size());
  const solvers::ResidualModelOf<Decay> model(decay, 2, n);

  // Inside the box: exact data, so the optimum is the generating point with zero cost; the
  // optimality tolerance 1e-8 bounds the parameter error far below 1e-6.
  const solvers::LeastSquaresResult free_fit = Fit(model, 5.0);
  std::printf("free:    %s\n", free_fit.OneLine().c_str());
  Check(free_fit.status == solvers::SolverStatus::kConverged, "free fit converges");
  Check(free_fit.parameters.size() == 1 && free_fit.parameters[0].size() == 2, "free fit: one gain set of 2");
  if (free_fit.parameters.size() == 1 && free_fit.parameters[0].size() == 2) {
    Check(std::abs(free_fit.parameters[0][0] - kA) < 1e-6, "free fit: a = 2");
    Check(std::abs(free_fit.parameters[0][1] - kB) < 1e-6, "free fit: b = 0.5");
  }
  Check(free_fit.final_cost < 1e-12, "free fit: zero residual");
  Check(free_fit.active_bounds.empty(), "free fit: no active bound");

  // b ≤ 0.3 excludes the optimum: the fit ends at b = 0.3, with a the linear least-squares
  // solution for that b, a = Σ y·e / Σ e², e = exp(−0.3·t).
  const solvers::LeastSquaresResult bounded = Fit(model, 0.3);
  std::printf("bounded: %s\n", bounded.OneLine().c_str());
  double ye = 0.0, ee = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = std::exp(-0.3 * decay.t[i]);
    ye += decay.y[i] * e;
    ee += e * e;
  }
  Check(bounded.status == solvers::SolverStatus::kConverged, "bounded fit converges");
  if (bounded.parameters.size() == 1 && bounded.parameters[0].size() == 2) {
    Check(bounded.parameters[0][1] == 0.3, "bounded fit: b on its upper bound");
    Check(std::abs(bounded.parameters[0][0] - ye / ee) < 1e-6, "bounded fit: a solves the linear problem at b = 0.3");
  } else {
    Check(false, "bounded fit: one gain set of 2");
  }
  Check(bounded.active_bounds.size() == 1 && bounded.active_bounds[0].name == "b" && bounded.active_bounds[0].upper &&
            bounded.active_bounds[0].consistent,
        "bounded fit: b reported on its upper bound, holding the optimum back");
  return consumer::Finish("solvers_consumer");
}
