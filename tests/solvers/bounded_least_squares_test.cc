// The bounded Levenberg–Marquardt method (issue 12) on box-constrained least-squares problems whose
// answer is known independently: a linear fit in boxes that put its optimum in the interior, on a
// face and at a vertex (reference: enumeration of every active set), Rosenbrock with bounds
// (analytic), a fit whose unconstrained optimum is far outside its box, and a non-zero-residual
// fit cross-checked against Ipopt (interior point, exact Hessian). Whenever a run says
// "converged", its optimality measure must be at most its tolerance, for both methods.

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>
#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "derrick/input_error.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/scalar.h"
#include "derrick/solvers/residual_model.h"

#include <catch2/catch.hpp>

namespace derrick::solvers {
namespace {

LeastSquaresProblem OneBlock(const ResidualModel& model, std::vector<BoundedParameter> parameters) {
  LeastSquaresProblem p;
  p.parameter_sets.push_back({"gains", std::move(parameters)});
  p.blocks.push_back({"block", &model, 0, 1.0});
  return p;
}

// The property every run must have, whatever the method: "converged" only with optimality held.
void CheckHonestStatus(const LeastSquaresResult& r) {
  INFO(r.OneLine());
  if (r.status == SolverStatus::kConverged) {
    CHECK(r.optimality >= 0.0);
    CHECK(r.optimality <= r.optimality_tolerance);
  }
}

// r = A·p − y with a fixed, well-conditioned 8×3 A: Σr² is a convex quadratic.
constexpr int kRows = 8, kCols = 3;
Eigen::Matrix<double, kRows, kCols> LinearA() {
  Eigen::Matrix<double, kRows, kCols> a;
  for (int i = 0; i < kRows; ++i)
    for (int j = 0; j < kCols; ++j) a(i, j) = std::cos(0.7 * (i + 1) * (j + 1)) + (i == j ? 2.0 : 0.0);
  return a;
}
Eigen::Matrix<double, kRows, 1> LinearY() {
  Eigen::Matrix<double, kRows, 1> y;
  for (int i = 0; i < kRows; ++i) y(i) = std::sin(1.3 * i) + 0.5;
  return y;
}

struct LinearFit {
  Eigen::Matrix<double, kRows, kCols> a = LinearA();
  Eigen::Matrix<double, kRows, 1> y = LinearY();
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int i = 0; i < kRows; ++i) {
      r[i] = T(-y(i));
      for (int j = 0; j < kCols; ++j) r[i] += a(i, j) * p[j];
    }
    return true;
  }
};

// The constrained minimiser of ‖A·p − y‖² in a box, by enumerating all 3^n active sets (each
// variable at its lower bound, its upper bound or free): the free variables solve the reduced
// least-squares problem, the pattern counts if they land inside the box, and the best such
// pattern is the optimum (the problem is convex, so the optimum's own active set is among them).
struct BoxedLinearOptimum {
  Eigen::Vector3d p;
  double cost = INFINITY;
  int active = 0;
  BoxedLinearOptimum(const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
    const auto a = LinearA();
    const auto y = LinearY();
    for (int pattern = 0; pattern < 27; ++pattern) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      std::vector<int> free;
      int code = pattern, bound = 0;
      for (int j = 0; j < 3; ++j, code /= 3) {
        if (code % 3 == 0) free.push_back(j);
        else x(j) = code % 3 == 1 ? lo[j] : hi[j], ++bound;
      }
      if (!free.empty()) {
        Eigen::MatrixXd af(kRows, free.size());
        for (std::size_t k = 0; k < free.size(); ++k) af.col(k) = a.col(free[k]);
        const Eigen::VectorXd xf = af.colPivHouseholderQr().solve(y - a * x);
        bool inside = true;
        for (std::size_t k = 0; k < free.size(); ++k) {
          x(free[k]) = xf(k);
          inside = inside && xf(k) >= lo[free[k]] && xf(k) <= hi[free[k]];
        }
        if (!inside) continue;
      }
      const double c = (a * x - y).squaredNorm();
      if (c < cost) cost = c, p = x, active = bound;
    }
  }
};

Eigen::Vector3d UnconstrainedLinearOptimum() { return LinearA().colPivHouseholderQr().solve(LinearY()); }

LeastSquaresResult SolveLinear(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                               const std::array<double, 3>& start) {
  static const ResidualModelOf<LinearFit> model(LinearFit{}, kCols, kRows);
  std::vector<BoundedParameter> params;
  for (int j = 0; j < 3; ++j) params.push_back({"p" + std::to_string(j), start[j], lo[j], hi[j], 1.0});
  LeastSquaresOptions o;
  o.optimality_tolerance = 1e-10;
  return SolveLeastSquares(OneBlock(model, params), o);
}

void CheckAgainstEnumeration(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                             const std::array<double, 3>& start, int expected_active) {
  const BoxedLinearOptimum reference(lo, hi);
  REQUIRE(reference.active == expected_active);  // the box does what the test case says
  const LeastSquaresResult r = SolveLinear(lo, hi, start);
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.status == SolverStatus::kConverged);
  for (int j = 0; j < 3; ++j) CHECK(r.parameters[0][j] == Approx(reference.p(j)).margin(1e-9));
  CHECK(r.final_cost == Approx(reference.cost).epsilon(1e-12));
  CHECK(static_cast<int>(r.active_bounds.size()) == expected_active);
  for (const ActiveBound& b : r.active_bounds) {
    CHECK(b.consistent);  // the gradient pushes out of the box: the bound holds the optimum back
    CHECK(r.parameters[0][b.index] == (b.upper ? hi[b.index] : lo[b.index]));  // exactly on it
  }
}

TEST_CASE("Bounded LM: a linear fit's optimum in the interior, on a face and at a vertex, as enumeration of the active sets gives",
          "[solvers][lm][bounds]") {
  const Eigen::Vector3d u = UnconstrainedLinearOptimum();
  SECTION("interior: the box contains the unconstrained optimum") {
    CheckAgainstEnumeration({u(0) - 1, u(1) - 1, u(2) - 1}, {u(0) + 1, u(1) + 1, u(2) + 1},
                            {u(0) + 0.5, u(1) - 0.5, u(2) + 0.3}, 0);
  }
  SECTION("face: one upper bound cuts the optimum off") {
    CheckAgainstEnumeration({u(0) - 2, u(1) - 2, u(2) - 2}, {u(0) - 0.5, u(1) + 2, u(2) + 2},
                            {u(0) - 1, u(1), u(2)}, 1);
  }
  SECTION("vertex: the whole box lies beyond the optimum") {
    CheckAgainstEnumeration({u(0) + 1, u(1) + 1, u(2) + 1}, {u(0) + 2, u(1) + 2, u(2) + 2},
                            {u(0) + 1.5, u(1) + 1.5, u(2) + 1.5}, 3);
  }
  SECTION("a start on the bounds, at a corner of the box, leaves the bounds that do not bind") {
    CheckAgainstEnumeration({u(0) - 2, u(1) - 2, u(2) - 2}, {u(0) - 0.5, u(1) + 2, u(2) + 2},
                            {u(0) - 2, u(1) + 2, u(2) - 2}, 1);
  }
}

TEST_CASE("Bounded LM refuses a start outside the box, for either method", "[solvers][lm][bounds]") {
  const Eigen::Vector3d u = UnconstrainedLinearOptimum();
  const ResidualModelOf<LinearFit> model(LinearFit{}, kCols, kRows);
  std::vector<BoundedParameter> params = {
      {"p0", u(0), u(0) - 1, u(0) + 1, 1.0}, {"p1", u(1) + 3, u(1) - 1, u(1) + 1, 1.0}, {"p2", u(2), u(2) - 1, u(2) + 1, 1.0}};
  for (LeastSquaresMethod m : {LeastSquaresMethod::kBoundedLevenbergMarquardt, LeastSquaresMethod::kCeresLevenbergMarquardt}) {
    LeastSquaresOptions o;
    o.method = m;
    CHECK_THROWS_AS(SolveLeastSquares(OneBlock(model, params), o), InputError);
    CHECK_THROWS_WITH(SolveLeastSquares(OneBlock(model, params), o),
                      Catch::Contains("'p1'") && Catch::Contains("outside its bounds"));
  }
}

// Two finite residual blocks whose weighted sum overflows: each block simulates, the cost does not.
struct Huge {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = 1e154 * (p[0] + 0.2);  // r² = 1.44e308 at p0 = 1: finite; two of them are not
    return true;
  }
};

TEST_CASE("Bounded LM: a cost that overflows at the start is refused by what it is, not by a block", "[solvers][lm]") {
  const ResidualModelOf<Huge> model(Huge{}, 1, 1);
  LeastSquaresProblem p = OneBlock(model, {{"p0", 1.0, 0.0, 2.0, 1.0}});
  p.blocks.push_back({"second", &model, 0, 1.0});
  // The fixture's premise: each block's cost is finite at the start, their sum is not.
  const double p0 = 1.0;
  double r = 0.0;
  Huge{}(&p0, &r);
  REQUIRE(std::isfinite(r * r));
  REQUIRE_FALSE(std::isfinite(r * r + r * r));
  // Indexing the blocks by "none failed" (-1) here ended in std::bad_alloc.
  CHECK_THROWS_WITH(SolveLeastSquares(p, LeastSquaresOptions{}), Catch::Contains("the cost at the start is not finite"));
}

// Rosenbrock as least squares, r = (10·(p1 − p0²), 1 − p0), in p0 ∈ [−1.5, 0.5], p1 ∈ [−0.5, 2].
// The unconstrained minimum (1, 1) is outside; along p0 = 0.5 the cost is 100·(p1 − 0.25)² + 0.25,
// and ∂f/∂p0 = −400·p0·(p1 − p0²) − 2·(1 − p0) = −1 < 0 at (0.5, 0.25): the upper bound of p0
// binds, and the constrained optimum is (0.5, 0.25) with Σr² = 0.25.
struct Rosenbrock {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = 10.0 * (p[1] - p[0] * p[0]);
    r[1] = 1.0 - p[0];
    return true;
  }
};

TEST_CASE("Bounded LM: Rosenbrock with bounds reaches (0.5, 0.25) with p0 on its upper bound", "[solvers][lm][bounds]") {
  const ResidualModelOf<Rosenbrock> model(Rosenbrock{}, 2, 2);
  const std::vector<BoundedParameter> params = {{"p0", -1.2, -1.5, 0.5, 1.0}, {"p1", 1.0, -0.5, 2.0, 1.0}};
  LeastSquaresOptions o;
  o.max_iterations = 200;
  const LeastSquaresResult r = SolveLeastSquares(OneBlock(model, params), o);
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.status == SolverStatus::kConverged);
  CHECK(r.parameters[0][0] == 0.5);
  CHECK(r.parameters[0][1] == Approx(0.25).margin(1e-9));
  CHECK(r.final_cost == Approx(0.25).epsilon(1e-12));
  REQUIRE(r.active_bounds.size() == 1);
  CHECK(r.active_bounds[0].name == "p0");
  CHECK(r.active_bounds[0].upper);
  CHECK(r.active_bounds[0].consistent);
  // f = 0.25 there, so ∂f/∂p0 = −1 is 4 relative to the cost, in unit scale.
  CHECK(r.active_bounds[0].multiplier == Approx(4.0).epsilon(1e-6));

  SECTION("an iteration limit is reported as such, never as converged") {
    LeastSquaresOptions few = o;
    few.max_iterations = 2;
    const LeastSquaresResult s = SolveLeastSquares(OneBlock(model, params), few);
    INFO(s.OneLine());
    CHECK(s.status == SolverStatus::kIterationLimit);
    CHECK(s.iterations == 2);
    CHECK(s.optimality > s.optimality_tolerance);
    CHECK(s.final_cost < s.initial_cost);
    CHECK_THAT(s.OneLine(), Catch::Contains("iteration limit"));
  }
}

// r_k = exp(p0·t_k) − 50·t_k − p1, t_k ∈ (0, 1]: the residuals vanish only for p0 of about 4 and
// beyond, far outside the box [0, 1] × [0, 1]; the fit must end on the bounds that hold it back.
struct FarOutside {
  static constexpr int kSamples = 20;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < kSamples; ++k) {
      const double t = 0.05 * (k + 1);
      r[k] = exp(p[0] * T(t)) - T(50.0 * t) - p[1];
    }
    return true;
  }
};

TEST_CASE("Bounded LM: an unconstrained optimum far outside the box ends on the right bounds", "[solvers][lm][bounds]") {
  const ResidualModelOf<FarOutside> model(FarOutside{}, 2, FarOutside::kSamples);
  const std::vector<BoundedParameter> params = {{"p0", 0.3, 0.0, 1.0, 1.0}, {"p1", 0.4, 0.0, 1.0, 1.0}};
  const LeastSquaresResult r = SolveLeastSquares(OneBlock(model, params), LeastSquaresOptions{});
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.status == SolverStatus::kConverged);
  // Every residual exp(p0·t) − 50t − p1 ≤ e^t − 50t < 0 wants larger p0 and smaller p1 at every
  // point of the box, so the optimum is the vertex (1, 0), each bound held by its multiplier.
  CHECK(r.parameters[0][0] == 1.0);
  CHECK(r.parameters[0][1] == 0.0);
  double cost = 0.0;
  for (int k = 0; k < FarOutside::kSamples; ++k) {
    const double t = 0.05 * (k + 1);
    cost += std::pow(std::exp(t) - 50.0 * t, 2);
  }
  CHECK(r.final_cost == Approx(cost).epsilon(1e-14));
  REQUIRE(r.active_bounds.size() == 2);
  for (const ActiveBound& b : r.active_bounds) CHECK(b.consistent);
}

// A decay fit to data with a deterministic ripple (non-zero residual at the optimum) in a box
// whose upper bound on a binds: y_k = 2·exp(−3t) + 0.5t + 0.01·sin(7k).
struct NoisyDecay {
  static constexpr int kSamples = 60;
  static double T_(int k) { return 0.03 * k; }
  static double Y(int k) { return 2.0 * std::exp(-3.0 * T_(k)) + 0.5 * T_(k) + 0.01 * std::sin(7.0 * k); }
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < kSamples; ++k) r[k] = T(Y(k)) - (p[0] * exp(-p[1] * T(T_(k))) + p[2] * T(T_(k)));
    return true;
  }
};

// The same problem for Ipopt: f = Σr², with the exact gradient and Hessian of the three-parameter
// model, bounds honoured exactly (bound_relax_factor 0).
class NoisyDecayNlp final : public Ipopt::TNLP {
 public:
  NoisyDecayNlp(std::array<double, 3> lo, std::array<double, 3> hi, std::array<double, 3> x0)
      : lo_(lo), hi_(hi), x0_(x0) {}
  std::array<double, 3> x{};
  double cost = 0.0;

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = 3, m = 0, nnz_jac = 0, nnz_h = 6, style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index, Ipopt::Number*,
                       Ipopt::Number*) override {
    for (int i = 0; i < 3; ++i) xl[i] = lo_[i], xu[i] = hi_[i];
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    for (int i = 0; i < 3; ++i) x[i] = x0_[i];
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* p, bool, Ipopt::Number& f) override {
    f = 0.0;
    for (int k = 0; k < NoisyDecay::kSamples; ++k) f += std::pow(Residual(p, k), 2);
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* p, bool, Ipopt::Number* g) override {
    g[0] = g[1] = g[2] = 0.0;
    for (int k = 0; k < NoisyDecay::kSamples; ++k) {
      const auto j = Gradient(p, k);
      for (int i = 0; i < 3; ++i) g[i] += 2.0 * Residual(p, k) * j[i];
    }
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Number*) override { return true; }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index*, Ipopt::Index*,
                  Ipopt::Number*) override {
    return true;
  }
  bool eval_h(Ipopt::Index, const Ipopt::Number* p, bool, Ipopt::Number sigma, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* row, Ipopt::Index* col, Ipopt::Number* h) override {
    static constexpr int kRow[6] = {0, 1, 1, 2, 2, 2}, kCol[6] = {0, 0, 1, 0, 1, 2};
    if (!h) {
      for (int e = 0; e < 6; ++e) row[e] = kRow[e], col[e] = kCol[e];
      return true;
    }
    double hh[3][3] = {};
    for (int k = 0; k < NoisyDecay::kSamples; ++k) {
      const double t = NoisyDecay::T_(k), e = std::exp(-p[1] * t), r = Residual(p, k);
      const auto j = Gradient(p, k);
      // ∇²r: r = y − a·e^{−bt} − c·t, so ∂²r/∂a∂b = t·e^{−bt}, ∂²r/∂b² = −a·t²·e^{−bt}.
      const double d2[3][3] = {{0, t * e, 0}, {t * e, -p[0] * t * t * e, 0}, {0, 0, 0}};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) hh[a][b] += 2.0 * (j[a] * j[b] + r * d2[a][b]);
    }
    for (int e = 0; e < 6; ++e) h[e] = sigma * hh[kRow[e]][kCol[e]];
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* p, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number f, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    for (int i = 0; i < 3; ++i) x[i] = p[i];
    cost = f;
  }

 private:
  static double Residual(const double* p, int k) {
    const double t = NoisyDecay::T_(k);
    return NoisyDecay::Y(k) - (p[0] * std::exp(-p[1] * t) + p[2] * t);
  }
  static std::array<double, 3> Gradient(const double* p, int k) {
    const double t = NoisyDecay::T_(k), e = std::exp(-p[1] * t);
    return {-e, p[0] * t * e, -t};
  }
  std::array<double, 3> lo_, hi_, x0_;
};

TEST_CASE("Bounded LM agrees with Ipopt on a non-zero-residual fit with an active bound", "[solvers][lm][bounds][ipopt]") {
  const std::array<double, 3> lo = {0.5, 0.1, -5.0}, hi = {1.8, 10.0, 5.0}, x0 = {1.0, 1.0, 0.0};
  Ipopt::SmartPtr<NoisyDecayNlp> nlp = new NoisyDecayNlp(lo, hi, x0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", 1e-12);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  REQUIRE(app->Initialize() == Ipopt::Solve_Succeeded);
  REQUIRE(app->OptimizeTNLP(nlp) == Ipopt::Solve_Succeeded);

  const ResidualModelOf<NoisyDecay> model(NoisyDecay{}, 3, NoisyDecay::kSamples);
  std::vector<BoundedParameter> params;
  for (int i = 0; i < 3; ++i) params.push_back({std::string(1, "abc"[i]), x0[i], lo[i], hi[i], 1.0});
  const LeastSquaresResult r = SolveLeastSquares(OneBlock(model, params), LeastSquaresOptions{});
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.status == SolverStatus::kConverged);
  REQUIRE(nlp->x[0] > hi[0] - 1e-6);  // Ipopt too has a on its upper bound (to its barrier's offset)
  CHECK(r.parameters[0][0] == hi[0]);
  for (int i = 1; i < 3; ++i) CHECK(r.parameters[0][i] == Approx(nlp->x[i]).margin(1e-6));
  CHECK(r.final_cost == Approx(nlp->cost).epsilon(1e-9));
  CHECK(r.final_cost <= nlp->cost * (1.0 + 1e-12));
  REQUIRE(r.active_bounds.size() == 1);
  CHECK(r.active_bounds[0].name == "a");
}

// r = (cos p, sin p, ε·(p − 1)): J'J = 1 + ε² but the true curvature of ½Σr² is only ε², the
// large-residual case where each Gauss–Newton step is (1 + ε²)/ε² = 5 times too short and plain
// Gauss–Newton converges with rate 0.8 (about 60 iterations to optimality 1e-6 from p = 0). The
// step doubling must take it there well within 25.
struct CurvatureOverstated {
  static constexpr double kEps = 0.5;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = cos(p[0]);
    r[1] = sin(p[0]);
    r[2] = kEps * (p[0] - 1.0);
    return true;
  }
};

// A cost whose value-only pass and derivative pass disagree, as a loop switching at round-off
// makes them (a sliding mode at its torque limit): the derivative pass (Jets) sees
// r = 1 − s + 100·s² for s = 5 − p, lowest near p = 4.995; the value-only pass (double) sees
// 0.5 everywhere, lower than the start's cost of 1 wherever a trial lands.
struct PassesDisagree {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    if constexpr (std::is_same_v<T, double>) {
      r[0] = 0.5 + 0.0 * p[0];
    } else {
      const T s = 5.0 - p[0];
      r[0] = 1.0 - s + 100.0 * s * s;
    }
    return true;
  }
};

TEST_CASE("Bounded LM: a step the value pass accepts but the derivative pass finds higher is refused", "[solvers][lm]") {
  const ResidualModelOf<PassesDisagree> model(PassesDisagree{}, 1, 1);
  LeastSquaresOptions o;
  o.max_iterations = 30;
  const LeastSquaresResult r = SolveLeastSquares(OneBlock(model, {{"p", 5.0, 0.0, 10.0, 1.0}}), o);
  INFO(r.OneLine());
  CheckHonestStatus(r);
  // The start, by the derivative pass, costs 1. An end above it was a step accepted on the value
  // pass's 0.25 and kept at the derivative pass's cost (a tune "stalled" 0.6 % above its start).
  CHECK(r.initial_cost == Approx(1.0));
  CHECK(r.final_cost <= r.initial_cost);
  // Where the derivative pass's cost is above its start (s > 0.01), no end point may lie.
  CHECK(5.0 - r.parameters[0][0] <= 0.01);
}

TEST_CASE("Bounded LM doubles a step whose model overstates the curvature, and converges fast", "[solvers][lm]") {
  const ResidualModelOf<CurvatureOverstated> model(CurvatureOverstated{}, 1, 3);
  LeastSquaresOptions o;
  o.optimality_tolerance = 1e-6;
  o.max_iterations = 25;
  const LeastSquaresResult r = SolveLeastSquares(OneBlock(model, {{"p", 0.0, -10.0, 10.0, 1.0}}), o);
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.status == SolverStatus::kConverged);
  CHECK(r.extrapolations > 0);
  // Σr² = 1 + ε²(p − 1)²: the minimiser is p = 1; optimality 1e-6 means |2ε²(p − 1)| ≤ 1e-6·f.
  CHECK(r.parameters[0][0] == Approx(1.0).margin(4e-6));
}

TEST_CASE("Either method: 'converged' only with the optimality measure within its tolerance, bounded LM never ends above Ceres",
          "[solvers][lm][bounds]") {
  const ResidualModelOf<NoisyDecay> decay(NoisyDecay{}, 3, NoisyDecay::kSamples);
  const ResidualModelOf<Rosenbrock> rosenbrock(Rosenbrock{}, 2, 2);
  const std::vector<LeastSquaresProblem> problems = {
      OneBlock(decay, {{"a", 1.0, 0.5, 1.8, 1.0}, {"b", 1.0, 0.1, 10.0, 1.0}, {"c", 0.0, -5.0, 5.0, 1.0}}),
      OneBlock(decay, {{"a", 1.0, 0.0, 10.0, 1.0}, {"b", 1.0, 0.1, 10.0, 1.0}, {"c", 0.0, -5.0, 5.0, 1.0}}),
      OneBlock(rosenbrock, {{"p0", -1.2, -1.5, 0.5, 1.0}, {"p1", 1.0, -0.5, 2.0, 1.0}}),
      OneBlock(rosenbrock, {{"p0", -1.2, -2.0, 2.0, 1.0}, {"p1", 1.0, -2.0, 2.0, 1.0}})};
  int converged = 0;
  for (const LeastSquaresProblem& problem : problems) {
    LeastSquaresResult by[2];
    for (int m = 0; m < 2; ++m) {
      LeastSquaresOptions o;
      o.method = m == 0 ? LeastSquaresMethod::kBoundedLevenbergMarquardt : LeastSquaresMethod::kCeresLevenbergMarquardt;
      o.max_iterations = 200;
      by[m] = SolveLeastSquares(problem, o);
      CHECK(by[m].optimality >= 0.0);  // always measured at the end, whichever method ran
      CheckHonestStatus(by[m]);
      converged += by[m].status == SolverStatus::kConverged;
    }
    CHECK(by[0].status == SolverStatus::kConverged);
    CHECK(by[0].final_cost <= by[1].final_cost * (1.0 + 1e-9));
  }
  CHECK(converged >= 4);  // the property above was exercised, not vacuous
}

// r(p) = (p − 7) − 0.8·(frac(2p) − 0.5): a trend towards p = 7 under a sawtooth whose teeth slope
// the other way (r' = −0.6 on every tooth). The derivative is exact on each tooth but points away
// from the minimum, so a gradient method walks to the edge of its tooth and stalls there; only
// steps across teeth see the trend. The global minimum is Σr² = 0, near p = 7.
struct Sawtooth {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    const double tooth = std::floor(2.0 * ValueOf(p[0]));
    r[0] = (p[0] - T(7.0)) - T(0.8) * (T(2.0) * p[0] - T(tooth) - T(0.5));
    return true;
  }
};

TEST_CASE("Bounded LM with the BOBYQA polish: a stalled run on a cost that is not smooth goes on, never ends higher",
          "[solvers][lm][polish]") {
  const ResidualModelOf<Sawtooth> model(Sawtooth{}, 1, 1);
  const LeastSquaresProblem problem = OneBlock(model, {{"p", 2.2, 0.0, 10.0, 1.0}});
  LeastSquaresOptions plain;
  const LeastSquaresResult stalled = SolveLeastSquares(problem, plain);
  INFO(stalled.OneLine());
  // The tooth of p = 2.2 ends at p = 2 with r = −4.6: the gradient method gets there and stops.
  REQUIRE(stalled.status != SolverStatus::kConverged);
  CHECK(stalled.final_cost == Approx(4.6 * 4.6).epsilon(1e-3));
  CHECK_FALSE(stalled.polished);

  LeastSquaresOptions polish = plain;
  polish.polish_evaluations = 200;
  const LeastSquaresResult r = SolveLeastSquares(problem, polish);
  INFO(r.OneLine());
  CheckHonestStatus(r);
  CHECK(r.polished);
  CHECK(r.polish_initial_cost == stalled.final_cost);
  CHECK(r.polish_evaluations >= 1);
  CHECK(r.polish_evaluations <= 200);
  CHECK(r.final_cost <= r.polish_initial_cost);
  // Across the teeth the trend wins: within a tooth of p = 7 (|r| ≤ 0.7 there, Σr² ≤ 0.49).
  CHECK(r.final_cost < 0.5);
  CHECK(std::abs(r.parameters[0][0] - 7.0) < 1.0);
  CHECK_THAT(r.termination, Catch::Contains("then BOBYQA"));

  SECTION("a run that converges is not polished") {
    const ResidualModelOf<Rosenbrock> rosenbrock(Rosenbrock{}, 2, 2);
    LeastSquaresOptions o = polish;
    o.max_iterations = 200;
    const LeastSquaresResult c =
        SolveLeastSquares(OneBlock(rosenbrock, {{"p0", -1.2, -1.5, 0.5, 1.0}, {"p1", 1.0, -0.5, 2.0, 1.0}}), o);
    CHECK(c.status == SolverStatus::kConverged);
    CHECK_FALSE(c.polished);
    CHECK(c.polish_evaluations == 0);
  }
}

}  // namespace
}  // namespace derrick::solvers
