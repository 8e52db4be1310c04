#pragma once

// Beyond the thesis (issue 18, item 3): moving-horizon estimation (MHE) of [string state, rock
// stiffness] on the same model and noise as the joint EKF (joint_bit_estimator.h), so the two
// compare like for like:
//
//   const ObserverModel m = MakeObserverModel(params, 3);                          // order 8
//   MovingHorizonEstimator mhe(m, bit, noise, Eigen::VectorXd::Zero(m.num_states()), 0.0, 1e4);
//   for (each sample k) {
//     mhe.Step(dt, tm[k], rop[k], phi_r[k + 1], omega_r[k + 1], wob[k + 1]);      // as the EKF's Step
//     use(mhe.bit_speed(), mhe.rock_stiffness(), mhe.TorqueOnBit(wob[k + 1], rop[k + 1]));
//   }
//
// Formulation. At sample k the window holds the last N sample intervals (fewer at the start),
// starting at s = k − N. The decision variables are
//   - the augmented state at the window's start, z_s = [x_s, ε_s] (ns + 1 values);
//   - per interval j = s … k − 1, a block of n + 2 values applied at its end:
//     - one angular impulse w_{j,i} (N·m·s) per lump i, added to the lump's speed: the process
//       noise of the EKF's Q (TorqueProcessNoise: an unknown torque of intensity q_T on every lump,
//       integrated over the sample, so w ~ N(0, q_T·dt));
//     - ε_{j+1}, the rock stiffness from the interval's end on: ε's random walk, one step
//       ε_{j+1} − ε_j ~ N(0, q_ε·dt) per interval, the EKF's ε noise.
//   It is full MHE: the window does not pretend the model is exact. The EKF adds the same Q·dt to
//   its covariance (DragBitKalmanStep), so with one RK4 substep a sample the two describe the same
//   discrete-time noise. (ε was once held over the window, its walk left to the arrival cost: right
//   for q_ε·N·dt ≪ its uncertainty, 1 Pa² for the defaults, but with q_ε = 1e6 Pa²/s a 10-sample
//   window then lagged the 1-sample one; docs/observers.md.)
// Within an interval ε is held (ε̇ = 0, as the EKF predicts); the states follow DragBitString (the
// string with the drag-bit torque (3.25)) by sim::Rk4 in the EKF's substeps. The window's cost is
//
//   ‖L_s⁻¹·(z_s − z̄_s)‖²                                   the arrival cost, P_s = L_s·L_sᵀ
//   + Σ_j Σ_i w_{j,i}²/(q_T·dt_j)                          the process noise
//   + Σ_j (ε_{j+1} − ε_j)²/(q_ε·dt_j)                      the rock's random walk
//   + Σ_{j=s+1…k} (φr_j − φ̂r_j)²/r_φ + (ωr_j − ω̂r_j)²/r_ω + (W_j − Ŵ_j)²/r_W
//
// with Ŵ_j = 2π·Rb·ξ·v·ε/ω̂b,j (3.25) while the bit cuts at sample j, and no W term while it does
// not (v ≤ 0 or |ω̂b,j| < min_bit_speed: ε is then not observable from that sample), exactly the
// EKF's measurement model (r_φ, r_ω, r_W its measurement variances). The angle noise of Q (a
// regularisation of P) is left out of the window and kept in the arrival covariance.
// Subject to 0 ≤ ε_j ≤ max_rock_stiffness at the start and at every interval's end, bounds of the
// least-squares engine (the bounded Levenberg–Marquardt of solvers/least_squares.h, with Jets for
// exact derivatives, on the normal equations: JᵀJ is well conditioned in these variables, and its
// Cholesky factor costs half the dense QR that took 60 % of a sample at order 8).
//
// Variables. The engine solves for the whitened deviation δ = L_s⁻¹·(z_s − z̄_s), with z ordered
// [ε, x] for the Cholesky factor, for w/√(q_T·dt) and for ε_{j+1}/√(q_ε·dt): every variable in
// units of its prior standard deviation (ε_{j+1} in that of its step), so the arrival cost is ‖δ‖²
// and JᵀJ ⪰ I on the start and the impulses however correlated P is. ε first makes it depend on δ0
// alone (ε = ε̄ + L00·δ0): its bounds stay bounds, as they are on every ε_{j+1}.
//
// Convergence. A projected gradient of ½·cost with every component at most τ (gradient_tolerance)
// in these variables: on the start and the impulses, where JᵀJ ⪰ I, that puts the solution within
// √n·τ prior standard deviations of the window's optimum (n variables). The engine's own test is relative to the cost,
// which is near round-off when the data fit the model (noise-free simulations): it is given
// 2τ/cost(warm start), which is never looser than the absolute test. Warm-started, one or two
// iterations meet it.
//
// Arrival cost. When the window is full and slides from s to s + 1, P_{s+1} is the EKF's covariance
// step (DragBitKalmanStep: the joint EKF's own prediction and Joseph update, with the sample s + 1
// measurements) from P_s. The prior mean, by arrival_prior:
//   - kFiltered (the default): the same EKF step of the prior mean, z̄_{s+1} = EKF(z̄_s, y_{s+1}),
//     linearised there: the arrival cost is an EKF running N samples behind the window. Prior and
//     window then count every measurement once, and on a linear model (no cut) the MHE's estimate
//     is the Kalman filter's for any N (the classical result; tests/estimators check it against
//     JointBitEstimator). Its gain over the EKF is in the nonlinear part: the cutting term
//     relinearised at every iteration over the window, and the bounds.
//   - kSmoothed: the previous solution's estimate of z_{s+1} (x_s propagated with the solved
//     impulses, ε the same), with the EKF step linearised at the previous solution's z_s. The
//     common shortcut, but the prior then already contains the window's measurements y_{s+2…k−1},
//     which the window counts again: it trusts old data too much (docs/observers.md has the
//     numbers).
//
// Warm start: the previous solution shifted one sample (its estimate of z_{s+1}, the blocks
// shifted, the newest impulses 0 and the newest ε the previous newest); until the window is full it only grows and the prior stays the
// initial one. A solve that does not converge within max_iterations still gives its best point
// (the engine never returns a point worse than its start): last_solve() says how it ended, and
// unconverged_solves() counts them. A window that cannot be evaluated at its warm start (a state
// that is no longer finite) or an arrival covariance that is no longer positive definite means the
// estimate has diverged: state() is NaN from then on, and last_solve() says why.
//
// Cost: ⌈(ns + 1 + N·(n + 2))/4⌉ Jet passes per Jacobian; a pass whose directions all lie in the
// blocks of interval j on runs the intervals before j in doubles (their derivatives are zero: the
// Jacobian is block lower triangular in time), so the passes cost about half the window on
// average. Then the normal equations of that many variables per LM iteration: O(N²·ns²) a sample,
// against the EKF's O(ns³). Meant for the thesis's low orders.
//
// Ownership: the estimator keeps its own copy of the ObserverModel. Scalar: double only (as the EKF).

#include <memory>
#include <string>

#include <Eigen/Dense>

#include "derrick/estimators/drag_bit_kalman_step.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/estimators/rock_stiffness_estimator.h"

namespace derrick::estimators {

/// Where the arrival cost is centred when the window slides (header, "Arrival cost").
enum class ArrivalPrior { kFiltered, kSmoothed };

struct MovingHorizonOptions {
  int window = 10;                    ///< N, sample intervals in the window (≥ 1)
  double max_rock_stiffness = 1e10;   ///< Pa, ε's upper bound (hard rock's intrinsic specific energy is < 1e9 Pa)
  int max_iterations = 20;            ///< Levenberg–Marquardt iterations per sample
  /// τ of the convergence test (header, "Convergence"): the largest projected gradient component
  /// of ½·cost in the whitened variables. Warm-started, a solve usually meets 1e-4 in one or two
  /// iterations.
  double gradient_tolerance = 1e-4;
  ArrivalPrior arrival_prior = ArrivalPrior::kFiltered;
};

/// How the last solve ended.
struct MovingHorizonSolve {
  bool converged = false;
  int iterations = 0;
  double cost = 0.0;  ///< the window's cost above at the solution
  std::string message;  ///< the engine's one-line summary
};

class MovingHorizonEstimator final {
 public:
  /// As JointBitEstimator's constructor, plus the MHE's options. Throws InputError (naming the
  /// parameter) for a wrong size, a value that is not finite, a variance or window that is not
  /// positive, or a start outside 0 ≤ ε ≤ max_rock_stiffness.
  MovingHorizonEstimator(const ObserverModel& model, const DragBitLaw& bit, const JointEstimatorNoise& noise,
                         const Eigen::VectorXd& initial, double initial_stiffness, double initial_stiffness_variance,
                         const MovingHorizonOptions& options = {});
  ~MovingHorizonEstimator();
  MovingHorizonEstimator(MovingHorizonEstimator&&) noexcept;
  MovingHorizonEstimator& operator=(MovingHorizonEstimator&&) noexcept;

  /// One sample of dt with Tm, v (m/s) held over it and the measurements φr, ωr, W at its end:
  /// slides the window and solves it. Throws InputError for dt ≤ 0 or a value that is not finite.
  void Step(double dt, double motor_torque, double rop, double phi_r, double omega_r, double wob);

  /// The estimate at the newest sample, z_k = [x_k, ε].
  const Eigen::VectorXd& state() const;
  double bit_speed() const;
  double rock_stiffness() const;
  /// T̂ = π·Rb²·v·ε̂/ω̂b (7.15) with the MHE's estimates (or Rb·W/(2ξ) while the bit does not cut).
  double TorqueOnBit(double wob, double rop) const;
  /// P_s of the arrival cost, (ns + 1)².
  const Eigen::MatrixXd& arrival_covariance() const;
  int window_samples() const;  ///< intervals in the window now (≤ N)
  const MovingHorizonSolve& last_solve() const;
  long unconverged_solves() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace derrick::estimators
