#include "derrick/estimators/moving_horizon_estimator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "derrick/estimators/drag_bit_string.h"
#include "derrick/input_error.h"
#include "derrick/sim/rk4.h"
#include "derrick/solvers/least_squares.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::estimators {
namespace {

using solvers::TuningJet;

// One sample interval of the window: its length and the inputs held over it, and the
// measurements at its end.
struct Sample {
  double dt, motor_torque, rop, phi_r, omega_r, wob;
  int substeps;
  // Whether the bit cuts at the interval's end: decided once, on the MHE's prediction when the
  // sample enters the window (as the EKF decides at its prediction), and held while it stays there.
  // Decided on the decision variables, the switch let the solver drop a sample's W term by holding
  // ω̂b on min_bit_speed (it sat at 0.1000 rad/s for 10 samples as the bit started to cut);
  // decided anew at every solve, it flip-flopped between solves.
  bool cuts = false;
};

void CheckFinite(double v, const std::string& what) {
  if (!std::isfinite(v)) throw InputError("moving-horizon estimator: " + what + " must be finite");
}

// "prefix<i>" (built by appending: GCC 12 warns falsely, -Wrestrict, on "literal" + std::string).
std::string Numbered(std::string prefix, int i) {
  prefix += std::to_string(i);
  return prefix;
}

}  // namespace

struct MovingHorizonEstimator::Impl {
  Impl(const ObserverModel& model, const DragBitLaw& bit, const JointEstimatorNoise& noise,
       const MovingHorizonOptions& o)
      : f(model, bit), f_jet(model, bit), rk4(model.num_states() + 1), kalman(model, noise), noise(noise), options(o),
        ns(model.num_states()), lumps(static_cast<int>(model.inertia.size())),
        inverse_inertia(model.inertia.cwiseInverse()) {}

  DragBitString<double> f;
  DragBitString<TuningJet> f_jet;
  sim::Rk4<DragBitString<double>> rk4;
  DragBitKalmanStep kalman;
  JointEstimatorNoise noise;
  MovingHorizonOptions options;
  int ns, lumps;
  Eigen::VectorXd inverse_inertia;  // 1/I per lump, kg⁻¹·m⁻²

  std::deque<Sample> window;    // the intervals s → s + 1, …, k − 1 → k
  Eigen::VectorXd prior;        // z̄_s
  Eigen::MatrixXd p;            // P_s
  // The window's start is solved for as its whitened deviation from the prior, δ = L⁻¹·(z_s − z̄_s)
  // in the order [ε, x] with P_s = L·Lᵀ in that order (`root`, lower triangular): the arrival cost
  // is then ‖δ‖², and the Jacobian stays well conditioned however correlated P is (the lumps'
  // angles move together, and the measurements pin them far tighter than the prior). ε first makes it depend on δ0 alone, ε = ε̄ + L00·δ0, so
  // its bounds stay bounds on one variable: `low` ≤ δ0 ≤ `high`.
  Eigen::MatrixXd root;
  double low = 0.0, high = 0.0;
  Eigen::VectorXd start;        // ẑ_s, the solution's window start
  // Per interval, oldest first, a block of lumps + 1 values: the angular impulses ŵ (N·m·s) added
  // at its end, then ε̂ (Pa) from its end on (the random walk's step taken there).
  std::vector<double> increments;
  Eigen::VectorXd now;          // ẑ_k
  MovingHorizonSolve solve;
  long unconverged = 0;
  solvers::LeastSquaresProblem problem;

  int block() const { return lumps + 1; }  // an interval's variables: its impulses and its end's ε
  int num_parameters() const { return ns + 1 + block() * static_cast<int>(window.size()); }
  int num_residuals() const { return ns + 1 + (lumps + 4) * static_cast<int>(window.size()); }

  template <typename T>
  const DragBitString<T>& Model() const {
    if constexpr (std::is_same_v<T, double>) {
      return f;
    } else {
      return f_jet;
    }
  }

  // z advanced over interval `j` of the window (ε held, as the EKF predicts), then the interval's
  // block v applied at its end: the lumps' angular impulses v[0 … lumps) added to their speeds
  // (state 2i + 1 in ObserverModel's layout [φr ωr φ1 ω1 … φb ωb]) and ε set to v[lumps].
  template <typename T>
  void Advance(sim::Rk4<DragBitString<T>>& integrator, int j, const T* v, VectorX<T>& z) const {
    const Sample& s = window[j];
    const double h = s.dt / s.substeps;
    const typename DragBitString<T>::Input u{T(s.motor_torque), s.rop};
    for (int i = 0; i < s.substeps; ++i) integrator.Step(Model<T>(), u, h, z);
    for (int i = 0; i < lumps; ++i) z(2 * i + 1) += v[i] * T(inverse_inertia(i));
    z(ns) = v[lumps];
  }

  // z_s from δ. On a bound of δ0 the value of ε is that bound exactly (not ε̄ + L00·δ0 rounded).
  template <typename T>
  void StartFrom(const T* d, VectorX<T>& z) const {
    const double anchor = ValueOf(d[0]) >= high ? options.max_rock_stiffness : ValueOf(d[0]) <= low ? 0.0 : prior(ns);
    const double at = ValueOf(d[0]) >= high ? high : ValueOf(d[0]) <= low ? low : 0.0;
    z(ns) = T(anchor) + T(root(0, 0)) * (d[0] - T(at));
    for (int i = 1; i <= ns; ++i) {
      T sum(prior(i - 1));
      for (int j = 0; j <= i; ++j) sum += T(root(i, j)) * d[j];
      z(i - 1) = sum;
    }
  }

  // δ of z_s (the warm start).
  Eigen::VectorXd Whitened(const Eigen::VectorXd& z) const {
    Eigen::VectorXd deviation(ns + 1);
    deviation << z(ns) - prior(ns), z.head(ns) - prior.head(ns);
    Eigen::VectorXd d = root.triangularView<Eigen::Lower>().solve(deviation);
    d(0) = std::clamp(d(0), low, high);
    return d;
  }

  // Interval j of the window from z (advanced in place), and its four residuals: ε's random-walk
  // step, then φr, ωr and W at its end (W only while the bit cuts there).
  template <typename T>
  void Interval(sim::Rk4<DragBitString<T>>& integrator, int j, const T* p, VectorX<T>& z, T* r) const {
    const T eps_before = z(ns);
    Advance(integrator, j, p + ns + 1 + j * block(), z);
    const Sample& s = window[j];
    r[0] = (z(ns) - eps_before) / std::sqrt(noise.stiffness_variance * s.dt);
    r[1] = (s.phi_r - z(0)) / std::sqrt(noise.angle_measurement);
    r[2] = (s.omega_r - z(1)) / std::sqrt(noise.speed_measurement);
    r[3] = s.cuts ? (s.wob - DragBitWeight(f.bit, s.rop, z(ns - 1), z(ns))) / std::sqrt(noise.wob_measurement) : T(0.0);
  }

  // The first interval whose variables carry a derivative in this Jet pass (0 when the window's
  // start does): the intervals before it are the same in every direction of the pass.
  template <typename T>
  int FirstSeededInterval(const T* p) const {
    const int n = num_parameters();
    int lead = 0;
    while (lead < n && p[lead].v.isZero()) ++lead;
    return lead <= ns ? 0 : (lead - ns - 1) / block();
  }

  // The residuals of the window's cost (moving_horizon_estimator.h) at p = [δ, block_0 … block_N−1].
  // A Jet pass whose directions all lie in later intervals runs the earlier ones in doubles: their
  // derivatives are zero, and a pass seeded at interval j then costs the window's last N − j
  // intervals (the Jacobian is block lower triangular in time).
  template <typename T>
  bool Residuals(const T* p, T* r) const {
    const int n = static_cast<int>(window.size());
    int q = 0;
    for (int i = 0; i <= ns; ++i) r[q++] = p[i];
    for (int j = 0; j < n; ++j) {
      const double weight = 1.0 / std::sqrt(noise.torque_variance * window[j].dt);
      for (int i = 0; i < lumps; ++i) r[q++] = p[ns + 1 + j * block() + i] * weight;
    }
    VectorX<T> z(ns + 1);
    int from = 0;
    if constexpr (!std::is_same_v<T, double>) {
      from = FirstSeededInterval(p);
      if (from > 0) {
        std::vector<double> values(num_parameters());
        for (size_t i = 0; i < values.size(); ++i) values[i] = p[i].a;
        Eigen::VectorXd zd(ns + 1);
        StartFrom(values.data(), zd);
        sim::Rk4<DragBitString<double>> plain(ns + 1);
        double rd[4];
        for (int j = 0; j < from; ++j) {
          Interval(plain, j, values.data(), zd, rd);
          for (const double v : rd) r[q++] = T(v);
        }
        z = zd.cast<T>();
      }
    }
    if (from == 0) StartFrom(p, z);
    sim::Rk4<DragBitString<T>> integrator(ns + 1);
    for (int j = from; j < n; ++j, q += 4) Interval(integrator, j, p, z, r + q);
    return true;
  }

  // ẑ at the end of interval `upto` − 1 of the window, from the solution (upto = 0: its start).
  Eigen::VectorXd Propagated(int upto) {
    Eigen::VectorXd z = start;
    for (int j = 0; j < upto; ++j) Advance(rk4, j, increments.data() + j * block(), z);
    return z;
  }

  void SetPrior(const Eigen::VectorXd& mean) {
    prior = mean;
    Eigen::MatrixXd eps_first(ns + 1, ns + 1);
    eps_first << p(ns, ns), p.row(ns).head(ns), p.col(ns).head(ns), p.topLeftCorner(ns, ns);
    // Joseph's form keeps P symmetric positive definite up to round-off; symmetrise that away.
    const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (eps_first + eps_first.transpose()));
    if (llt.info() != Eigen::Success) {
      Diverge("the arrival-cost covariance is no longer positive definite");
      return;
    }
    root = llt.matrixL();
    low = (0.0 - prior(ns)) / root(0, 0);
    high = (options.max_rock_stiffness - prior(ns)) / root(0, 0);
  }

  // The window moves on by one interval: the arrival cost to s + 1 (header: "Arrival cost").
  void Slide() {
    const Sample& oldest = window.front();
    // Filtered: the EKF step of the prior itself (at its own mean). Smoothed: linearised at, and
    // centred on, the previous solution.
    const bool smoothed = options.arrival_prior == ArrivalPrior::kSmoothed;
    Eigen::VectorXd mean = smoothed ? start : prior;
    kalman.Predict(f, rk4, oldest.dt, oldest.motor_torque, oldest.rop, mean, p);
    kalman.Update(f.bit, oldest.rop, oldest.phi_r, oldest.omega_r, oldest.wob, mean, p);
    start = Propagated(1);
    SetPrior(smoothed ? start : mean);
    window.pop_front();
    increments.erase(increments.begin(), increments.begin() + block());
  }

  void Solve();

  // From now on the estimate is NaN (what a diverged estimator reports, e.g. to the observers job).
  void Diverge(const std::string& why) {
    diverged = true;
    now.setConstant(std::numeric_limits<double>::quiet_NaN());
    solve = {false, 0, std::numeric_limits<double>::quiet_NaN(), "diverged: " + why};
    ++unconverged;
  }
  bool diverged = false;
};

void MovingHorizonEstimator::Impl::Solve() {
  const int n = num_parameters();
  std::vector<solvers::BoundedParameter>& params = problem.parameter_sets[0].parameters;
  for (int i = static_cast<int>(params.size()); i < n; ++i) {  // the window grew by one interval
    const int j = (i - ns - 1) / block(), within = (i - ns - 1) % block();
    params.push_back({within < lumps ? Numbered(Numbered("impulse_", j) + "_lump_", within)
                                     : Numbered("rock_stiffness_after_", j)});
  }
  params.resize(n);
  const Eigen::VectorXd d = Whitened(start);
  for (int i = 0; i <= ns; ++i) params[i].initial = d(i);
  params[0].lower = low;
  params[0].upper = high;
  // Each in units of its own prior step: an impulse's √(q_T·dt), a step of ε's walk √(q_ε·dt),
  // with ε bounded at every interval's end as at the start.
  for (int i = ns + 1; i < n; ++i) {
    const int j = (i - ns - 1) / block();
    const bool stiffness = (i - ns - 1) % block() == lumps;
    params[i].initial = increments[i - ns - 1];
    params[i].scale = std::sqrt((stiffness ? noise.stiffness_variance : noise.torque_variance) * window[j].dt);
    params[i].lower = stiffness ? 0.0 : -1e300;
    params[i].upper = stiffness ? options.max_rock_stiffness : 1e300;
  }
  const auto residual = [this](const auto* pp, auto* r) { return Residuals(pp, r); };
  const solvers::ResidualModelOf<decltype(residual)> model(residual, n, num_residuals());
  problem.blocks[0].model = &model;
  solvers::LeastSquaresOptions lso;
  lso.linear_solver = solvers::LinearSolver::kDenseNormalCholesky;
  lso.max_iterations = options.max_iterations;
  // The header's "Convergence": the engine's test is relative to the cost at the end, f, which
  // is at most the warm start's f0; a tolerance of 2τ/f0 on it therefore means max|Jᵀr| ≤ τ·f/f0 ≤ τ.
  Eigen::VectorXd warm(n), r(num_residuals());
  for (int i = 0; i < n; ++i) warm(i) = params[i].initial;
  Residuals(warm.data(), r.data());
  lso.optimality_tolerance = std::min(1e300, 2.0 * options.gradient_tolerance / r.squaredNorm());
  solvers::LeastSquaresResult result;
  try {
    result = solvers::SolveLeastSquares(problem, lso);
  } catch (const InputError& e) {  // the warm start cannot be simulated: the estimate has diverged
    problem.blocks[0].model = nullptr;
    Diverge(e.what());
    return;
  }
  problem.blocks[0].model = nullptr;
  const std::vector<double>& x = result.parameters[0];
  StartFrom(x.data(), start);
  increments.assign(x.begin() + ns + 1, x.end());
  now = Propagated(static_cast<int>(window.size()));
  solve = {result.converged(), result.iterations, result.final_cost, result.OneLine()};
  if (!solve.converged) ++unconverged;
}

MovingHorizonEstimator::MovingHorizonEstimator(const ObserverModel& model, const DragBitLaw& bit,
                                               const JointEstimatorNoise& noise, const Eigen::VectorXd& initial,
                                               double initial_stiffness, double initial_stiffness_variance,
                                               const MovingHorizonOptions& options) {
  const std::string where = "moving-horizon estimator: ";
  if (options.window < 1) throw InputError(where + "the window must be >= 1 sample, not " + std::to_string(options.window));
  if (!(options.max_rock_stiffness > 0.0) || !std::isfinite(options.max_rock_stiffness)) {
    throw InputError(where + "max_rock_stiffness must be a finite value > 0 Pa");
  }
  if (options.max_iterations < 1) throw InputError(where + "max_iterations must be >= 1");
  if (!(options.gradient_tolerance > 0.0) || !std::isfinite(options.gradient_tolerance)) {
    throw InputError(where + "gradient_tolerance must be a finite value > 0");
  }
  if (initial.size() != model.num_states() || !initial.allFinite()) {
    throw InputError(where + "the initial state must have " + std::to_string(model.num_states()) + " finite values");
  }
  if (!(initial_stiffness >= 0.0 && initial_stiffness <= options.max_rock_stiffness)) {
    throw InputError(where + "the initial rock stiffness must lie in [0, max_rock_stiffness]");
  }
  if (!(initial_stiffness_variance > 0.0) || !std::isfinite(initial_stiffness_variance)) {
    throw InputError(where + "the initial stiffness variance must be a finite value > 0 Pa^2");
  }
  if (!(noise.torque_variance > 0.0) || !std::isfinite(noise.torque_variance)) {
    throw InputError(where + "the torque variance must be a finite value > 0 (N.m)^2/s");
  }
  ValidateDragBitLaw(bit, initial_stiffness);
  impl_ = std::make_unique<Impl>(model, bit, noise, options);
  Impl& m = *impl_;
  m.start.resize(m.ns + 1);
  m.start << initial, initial_stiffness;
  m.now = m.start;
  // The EKF's initial covariance (joint_bit_estimator.cc), so that both start from the same prior.
  m.p = Eigen::MatrixXd::Identity(m.ns + 1, m.ns + 1);
  m.p(m.ns, m.ns) = initial_stiffness_variance;
  m.SetPrior(m.start);
  solvers::ParameterSet set{"window", {}};
  set.parameters.push_back({"rock_stiffness_whitened"});
  for (int i = 0; i < m.ns; ++i) set.parameters.push_back({Numbered("state_whitened_", i)});
  m.problem.parameter_sets.push_back(std::move(set));
  m.problem.blocks.push_back({"window", nullptr, 0, 1.0});
}

MovingHorizonEstimator::~MovingHorizonEstimator() = default;
MovingHorizonEstimator::MovingHorizonEstimator(MovingHorizonEstimator&&) noexcept = default;
MovingHorizonEstimator& MovingHorizonEstimator::operator=(MovingHorizonEstimator&&) noexcept = default;

void MovingHorizonEstimator::Step(double dt, double tm, double rop, double phi, double omega, double wob) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("moving-horizon estimator: dt must be a finite value > 0 s");
  CheckFinite(tm, "the motor torque");
  CheckFinite(rop, "the rate of penetration");
  CheckFinite(phi, "the top-drive angle");
  CheckFinite(omega, "the top-drive speed");
  CheckFinite(wob, "the weight on bit");
  Impl& m = *impl_;
  if (m.diverged) return;
  if (static_cast<int>(m.window.size()) == m.options.window) m.Slide();
  if (m.diverged) return;
  m.window.push_back({dt, tm, rop, phi, omega, wob, m.kalman.Substeps(dt)});
  // Warm start of the new interval: no impulse, ε as it ends the previous one; the prediction it
  // gives decides whether the bit cuts there (Sample::cuts).
  const double eps = m.increments.empty() ? m.start(m.ns) : m.increments.back();
  m.increments.resize(m.increments.size() + m.block(), 0.0);
  m.increments.back() = eps;
  Eigen::VectorXd predicted = m.now;
  m.Advance(m.rk4, static_cast<int>(m.window.size()) - 1, m.increments.data() + m.increments.size() - m.block(),
            predicted);
  m.window.back().cuts = std::isfinite(predicted(m.ns - 1)) && DragBitCuts(m.f.bit, rop, predicted(m.ns - 1));
  m.Solve();
}

const Eigen::VectorXd& MovingHorizonEstimator::state() const { return impl_->now; }
double MovingHorizonEstimator::bit_speed() const { return impl_->now(impl_->ns - 1); }
double MovingHorizonEstimator::rock_stiffness() const { return impl_->now(impl_->ns); }
double MovingHorizonEstimator::TorqueOnBit(double wob, double rop) const {
  return DragBitTorque(impl_->f.bit, wob, rop, bit_speed(), rock_stiffness());
}
const Eigen::MatrixXd& MovingHorizonEstimator::arrival_covariance() const { return impl_->p; }
int MovingHorizonEstimator::window_samples() const { return static_cast<int>(impl_->window.size()); }
const MovingHorizonSolve& MovingHorizonEstimator::last_solve() const { return impl_->solve; }
long MovingHorizonEstimator::unconverged_solves() const { return impl_->unconverged; }

}  // namespace derrick::estimators
