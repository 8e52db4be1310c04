// 5.1.2 extended state observer: binomial gains (5.10)–(5.11), (5.16), (5.24), (5.29), their discrete
// counterpart, and the observer's behaviour (convergence, polynomial disturbances, saturation).

#include "derrick/control/extended_state_observer.h"

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "derrick/control/adrc.h"
#include "derrick/control/controller_presets.h"
#include "derrick/control/eso_gains.h"
#include "derrick/model/hoist_plant.h"
#include "derrick/sim/simulator.h"
#include "support/jet_check.h"

namespace derrick::control {
namespace {

constexpr double kEps = 2.2e-16;

// An n-fold defective eigenvalue moves by about (ε·‖M‖)^(1/n) under rounding, so eigenvalue checks
// of (s + ω0)^n use that tolerance (times a safety factor of 10). The nilpotency of (M − λ0·I) and
// the trace are well conditioned and are checked tightly.
double DefectiveTolerance(const Eigen::MatrixXd& m, int n) {
  return 10.0 * std::pow(kEps * m.norm(), 1.0 / n);
}

void CheckRepeatedEigenvalue(const Eigen::MatrixXd& m, double lambda0, double scale) {
  const int n = static_cast<int>(m.rows());
  const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(m).eigenvalues();
  const double tol = DefectiveTolerance(m, n) * scale;
  for (int i = 0; i < n; ++i) {
    INFO("order " << n << ", eigenvalue " << ev[i] << " vs " << lambda0 << ", tol " << tol);
    CHECK(std::abs(ev[i] - std::complex<double>(lambda0, 0.0)) <= tol);
  }
  // trace/n = λ0 and (M − λ0·I)^n = 0 (Cayley–Hamilton for the characteristic polynomial (z − λ0)^n).
  CHECK(m.trace() / n == Approx(lambda0).epsilon(1e-12).margin(1e-12 * scale));
  Eigen::MatrixXd shifted = m - lambda0 * Eigen::MatrixXd::Identity(n, n), power = shifted;
  for (int k = 1; k < n; ++k) power = power * shifted;
  INFO("order " << n << ": |(M - l0 I)^n| = " << power.norm());
  CHECK(power.norm() <= 1e-9 * std::pow(std::max(1.0, shifted.norm()), n));
}

TEST_CASE("(5.11), (5.16): binomial ESO gains beta_i = C(n,i) w0^i", "[control][eso]") {
  const double w0 = 48.4;
  const VectorX<double> b2 = BinomialEsoGains(2, w0);
  CHECK(b2[0] == Approx(2 * w0));  // (5.11)
  CHECK(b2[1] == Approx(w0 * w0));
  const VectorX<double> b4 = BinomialEsoGains(4, 2.0);
  CHECK(b4[0] == 8.0);
  CHECK(b4[1] == 24.0);
  CHECK(b4[2] == 32.0);
  CHECK(b4[3] == 16.0);
  CHECK(BinomialCoefficient(8, 4) == 70.0);
  CHECK_THROWS_AS(BinomialEsoGains(0, 1.0), InputError);
  CHECK_THROWS_AS(BinomialEsoGains(kMaxEsoOrder + 1, 1.0), InputError);
}

TEST_CASE("(5.16) continuous ESO poles: eig(A - L C) = -w0 for orders 2..8", "[control][eso]") {
  for (int n = 2; n <= 8; ++n) {
    // Unscaled with a moderate ω0, where the entries ω0^i stay O(1) …
    CheckRepeatedEigenvalue(ContinuousEsoErrorMatrix(BinomialEsoGains(n, 1.7)), -1.7, 1.7);
    // … and the thesis's ω0 = 48.4 in the time-scaled coordinates z_i·ω0^(1−i) (an exact similarity),
    // where ‖A − L·C‖ would otherwise be ω0^n and bury the check in rounding.
    const double w0 = 48.4;
    Eigen::MatrixXd m = ContinuousEsoErrorMatrix(BinomialEsoGains(n, w0));
    Eigen::VectorXd d(n);
    for (int i = 0; i < n; ++i) d[i] = std::pow(w0, i);
    m = d.asDiagonal().inverse() * m * d.asDiagonal() / w0;
    CheckRepeatedEigenvalue(m, -1.0, 1.0);
  }
}

TEST_CASE("discrete ESO poles: eig of the error dynamics = exp(-w0 h) for orders 2..8", "[control][eso]") {
  struct Case {
    double w0, h;
  };
  for (const Case c : {Case{48.4, 1e-5}, Case{155.6, 1e-4}, Case{48.0, 1e-3}, Case{300.0, 1e-2}}) {
    for (EsoForm form : {EsoForm::kCurrent, EsoForm::kPredictor}) {
      for (int n = 2; n <= 8; ++n) {
        INFO("w0 " << c.w0 << ", h " << c.h << ", form " << static_cast<int>(form) << ", order " << n);
        const VectorX<double> l = DiscreteEsoGains(n, c.w0, c.h, form);
        // The time-scaled coordinates w_i = h^(i−1)·z_i (exact similarity) keep ‖M‖ = O(1).
        Eigen::MatrixXd m = DiscreteEsoErrorMatrix(l, c.h, form);
        Eigen::VectorXd d(n);
        for (int i = 0; i < n; ++i) d[i] = std::pow(c.h, i);
        m = d.asDiagonal() * m * d.asDiagonal().inverse();
        CheckRepeatedEigenvalue(m, std::exp(-c.w0 * c.h), 1.0);
      }
    }
  }
  // The n = 2 current-estimator gains in closed form (Miklosovic, Radke & Gao 2006):
  // L = [1 − β², (1 − β)²/h] with β = e^(−ω0·h).
  const double w0 = 48.4, h = 1e-4, beta = std::exp(-w0 * h);
  const VectorX<double> l2 = DiscreteEsoGains(2, w0, h);
  CHECK(l2[0] == Approx(1 - beta * beta).epsilon(1e-12));
  CHECK(l2[1] == Approx((1 - beta) * (1 - beta) / h).epsilon(1e-12));
}

TEST_CASE("ESO forward Euler: poles at 1 - w0 h, gains h*beta", "[control][eso]") {
  EsoParams<double> p;
  p.order = 4;
  p.omega0 = 48.4;
  p.discretization = EsoDiscretization::kForwardEuler;
  const double h = 1e-4;
  const ExtendedStateObserver<double> eso(p, h);
  const VectorX<double> beta = BinomialEsoGains(4, 48.4);
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(4, 4) + h * ContinuousEsoErrorMatrix(beta);
  for (int i = 0; i < 4; ++i) CHECK(eso.gains()[i] == Approx(h * beta[i]).epsilon(1e-14));
  Eigen::VectorXd d(4);
  for (int i = 0; i < 4; ++i) d[i] = std::pow(h, i);
  CheckRepeatedEigenvalue(d.asDiagonal() * m * d.asDiagonal().inverse(), 1.0 - 48.4 * h, 1.0);
  p.omega0 = 2.0 / h;
  CHECK_THROWS_AS(ExtendedStateObserver<double>(p, h), InputError);
}

// The sampled plant ẏ = f(t) + b0·u with a piecewise-constant u is simulated exactly (f polynomial
// in t, integrated analytically), and the observer runs on its samples.
struct ChainPlantRun {
  double final_error;  ///< |f̂ − f| at the end
  double final_y_error;
};

ChainPlantRun RunChainPlant(int order, EsoDiscretization disc, double f0, double f_rate, double duration) {
  const double h = 1e-3, b0 = -2.0, w0 = 40.0;
  EsoParams<double> p;
  p.order = order;
  p.omega0 = w0;
  p.b0 = b0;
  p.discretization = disc;
  ExtendedStateObserver<double> eso(p, h);
  double y = 0.3, u_prev = 0.0;
  const int steps = static_cast<int>(std::lround(duration / h));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * h;
    eso.Update(y, u_prev);
    const double u = std::sin(7.0 * t);  // any known input
    // y(t+h) = y + ∫(f0 + f_rate·τ + b0·u) dτ over [t, t+h].
    y += h * (f0 + f_rate * (t + 0.5 * h) + b0 * u);
    u_prev = u;
  }
  const double t_end = steps * h;
  return {std::abs(eso.disturbance() - (f0 + f_rate * t_end)), std::abs(eso.output_estimate() - y)};
}

TEST_CASE("ESO estimates a constant disturbance exactly and a ramp per its order (9.2.3)", "[control][eso]") {
  // ZOH current form: for constant f the model is exact, so the error decays as the poles say;
  // after 1 s = 40/ω0 the remainder is ~ (ω0·t)^(n−1)·e^(−ω0·t) ≈ 1e-11 (n = 2) relative.
  for (int n : {2, 3, 4}) {
    const ChainPlantRun r = RunChainPlant(n, EsoDiscretization::kZohCurrent, 6.0, 0.0, 1.5);
    INFO("order " << n);
    CHECK(r.final_error < 1e-6 * 6.0);
  }
  // A ramp f = f0 + c·t: the 2nd-order ESO (f^(1) ≈ 0 assumed, (5.4)) lags by 2c/ω0 (its steady-state
  // error from ė1 = e2 − β1·e1, ė2 = c − β2·e1); the 3rd order models ḟ and tracks it exactly.
  const double c = 3.0, w0 = 40.0;
  const ChainPlantRun r2 = RunChainPlant(2, EsoDiscretization::kZohCurrent, 1.0, c, 2.0);
  CHECK(r2.final_error == Approx(2.0 * c / w0).epsilon(0.03));  // 3 %: sampling at ω0·h = 0.04
  const ChainPlantRun r3 = RunChainPlant(3, EsoDiscretization::kZohCurrent, 1.0, c, 2.0);
  CHECK(r3.final_error < 1e-6);
  // The predictor and Euler forms converge too (the Euler one to within its O(ω0·h) model error
  // of the midpoint integration, which is zero for constant f).
  CHECK(RunChainPlant(3, EsoDiscretization::kZohPredictor, 6.0, 0.0, 1.5).final_error < 1e-6 * 6.0);
  CHECK(RunChainPlant(3, EsoDiscretization::kForwardEuler, 6.0, 0.0, 1.5).final_error < 1e-6 * 6.0);
}

TEST_CASE("ESO extended state stays bounded while the actuator saturates (applied input fed)", "[control][eso]") {
  // ADRC (Appendix B initial gains) on the field hoist, hoisting at 0.6 m/s from rest: the step
  // saturates the 1e5 N·m drawworks for tens of milliseconds. The true lumped disturbance of
  // v̇ = f + b0·τ is f = (Ws − Kf·v)/M ≈ 6.0 m/s² throughout.
  const auto plant = model::MakeHoistPlant<double>(model::FieldRig(), 100, true);
  using P = model::HoistPlant<double>;
  const P::State x0 = plant.RestingState(0.0, 0.0);
  const model::HookLoad<double> load = plant.motion().LoadAt(0.0);
  const double f_true = load.submerged_weight / load.equivalent_mass;
  const double h = 5e-6, b0 = VerticalInputGain(plant);
  auto run = [&](EsoInput input, double& max_f, int& saturated) {
    AdrcOptions<double> o;
    o.eso_input = input;
    Adrc<double> c(FieldVerticalAdrc<double>(b0, TuningColumn::kInitial), h, 1e5, o);
    c.Initialize(LoopInput<double>{0.0, 0.0, 0.0, x0[0]}, x0[0]);
    struct Loop {
      Adrc<double>* c;
      double max_f = 0.0;
      int saturated = 0;
      void Exogenous(int64_t, double, P::Input&) {}
      void Sample(int64_t, double, const P::State& x, P::Input& u) {
        u.motor_command = c->Update(LoopInput<double>{-0.6, x[3], 0.0, 0.0});
        max_f = std::max(max_f, std::abs(c->observer().disturbance()));
        if (std::abs(u.motor_command) >= 1e5) ++saturated;
      }
      void Log(int64_t, double, const P::State&, const P::Input&) {}
    } loop{&c};
    P::State x = x0;
    P::Input u{x0[0], 0.0, 0.0};
    try {
      sim::Simulate(plant, sim::MakeClock(h, 1.5, h, h, "test"), loop, x, u, 1e6);
    } catch (const DivergenceError&) {
      max_f = std::numeric_limits<double>::infinity();  // wound up until the state diverged
    }
    max_f = std::max(max_f, loop.max_f);
    saturated = loop.saturated;
    return x[3];
  };
  double max_clamped = 0, max_unclamped = 0;
  int sat_clamped = 0, sat_unclamped = 0;
  const double v_end = run(EsoInput::kClampedCommand, max_clamped, sat_clamped);
  run(EsoInput::kUnclampedCommand, max_unclamped, sat_unclamped);
  INFO("max |f_hat|: clamped input " << max_clamped << ", unclamped " << max_unclamped << "; f = " << f_true);
  REQUIRE(sat_clamped >= 100);  // saturated for ≥ 0.5 ms
  // Fed the applied torque, f̂ stays within 2·|f| + the transient of the start (bounded), and the
  // loop reaches the reference (the Appendix B loop closes at P/(1 − D) = 6.2 rad/s, so 1.5 s is 9 time constants).
  CHECK(max_clamped < 2.0 * f_true);
  CHECK(v_end == Approx(-0.6).epsilon(1e-3));
  // Fed the unclamped wish, f̂ absorbs b0·(u_wish − u_applied) and winds up far beyond.
  CHECK(max_unclamped > 10.0 * max_clamped);
}

TEST_CASE("ESO with Jet: d(estimate)/d(w0, b0) agrees with central differences", "[control][eso][jet]") {
  for (EsoDiscretization disc :
       {EsoDiscretization::kZohCurrent, EsoDiscretization::kZohPredictor, EsoDiscretization::kForwardEuler}) {
    auto f = [disc](const auto& in) {
      using S = typename std::decay_t<decltype(in)>::value_type;
      EsoParams<S> p;
      p.order = 4;
      p.omega0 = in[0];
      p.b0 = in[1];
      p.discretization = disc;
      ExtendedStateObserver<S> eso(p, 1e-3);
      for (int k = 0; k < 200; ++k) {
        const double t = k * 1e-3;
        eso.Update(S(std::sin(3.0 * t) + 0.5 * t), S(std::cos(5.0 * t)));
      }
      return std::vector<S>(eso.state().data(), eso.state().data() + 4);
    };
    INFO("discretisation " << static_cast<int>(disc));
    testing::CheckJetAgainstCentralDifferences<2>(f, {60.0, -1.5}, 1e-6);
  }
}

}  // namespace
}  // namespace derrick::control
