#pragma once

// Gain syntheses for the two-output bit-speed observer x̂' = A·x̂ + B·Tm + L·(y − C·x̂) of (7.9),
// and the analysis every one of them is reported with: where the eigenvalues of A − L·C actually are.
//
//   const ObserverModel m = MakeObserverModel(params, 3);                 // order 8
//   const Eigen::MatrixXd l_thesis = ThesisBinomialGain(8, 2.3, 1.0);     // (7.10) as printed
//   const Eigen::MatrixXd l_placed = PlaceObserverPoles(m, poles).gain;   // any poles
//   const KalmanGain k = SteadyStateKalmanGain(m, q, r);                   // from noise covariances
//   const ObserverAnalysis report = AnalyseObserver(m, l_thesis);         // eigenvalues, stable?
//
// Why three: (7.10) gives each output's column the coefficients of (s + ω)^(2n+2), as an ESO of a
// chain of integrators would need (5.16), but the string is not a chain of integrators and has two
// outputs, so nothing puts the poles of A − L·C at −ω1 or −ω2; the analysis shows where they go
// (for the thesis's ω1 = 2.3, ω2 = 1 rad/s the 4th-order observer is stable, higher orders can be
// unstable, and the gains grow like C(2n+2, n+1)·ω^(2n+2)). Pole placement puts them where asked,
// and the Kalman gain is the optimal one for given process and measurement noise.

#include <complex>
#include <string>

#include <Eigen/Dense>

#include "derrick/estimators/observer_model.h"

namespace derrick::estimators {

/// (7.5)/(7.10) exactly as printed: row k (1-based) of L is [C(N, N−k)·ω1^k, C(N, N−k)·ω2^k],
/// N = order = 2n + 2. Throws InputError unless order ≥ 2 is even and ω1, ω2 > 0.
Eigen::MatrixXd ThesisBinomialGain(int order, double omega1, double omega2);

struct PolePlacement {
  Eigen::MatrixXd gain;        ///< L, ns × 2
  double condition = 0.0;      ///< 2-norm condition number of the eigenvector matrix X
};

/// L with eig(A − L·C) = `poles` (ns values, complex ones in conjugate pairs), by the
/// Sylvester-equation method on the dual pair (Aᵀ, Cᵀ): for each pole λj, (Aᵀ − λj·I)·xj = Cᵀ·gj
/// with fixed, seeded directions gj, then Lᵀ = G·X⁻¹. Each column is one sparse LU solve of the
/// banded string matrix (O(n) each), not Ackermann's controllability matrix, whose condition grows
/// exponentially with the order. The condition number of the eigenvector matrix X, returned, measures
/// how far round-off can move the poles (its growth with order is the limit of any placement with
/// two outputs). Throws InputError for a wrong count, an unpaired complex pole, or a pole that is an
/// eigenvalue of A.
PolePlacement PlaceObserverPoles(const ObserverModel& m, const Eigen::VectorXcd& poles);

/// The placement counterpart of "(s + ω)^ns": ns distinct real poles −ω·(1 + 0.5·k/ns),
/// k = 0 … ns − 1, all within 50 % of −ω. A pole repeated ns times cannot be placed with 2 outputs
/// (its geometric multiplicity would be at most 2, and the Sylvester method needs distinct poles).
Eigen::VectorXcd NearBinomialPoles(int ns, double omega);

/// The string's own eigenvalues moved left by `shift` (1/s): λ − shift for every eigenvalue λ of A.
/// The observer then keeps the string's mode shapes and frequencies and only decays faster, which
/// keeps the eigenvector matrix of the placement well conditioned; clustered poles (as
/// NearBinomialPoles) make it ill conditioned (1.6e10 at order 8 on the field string), and round-off
/// then moves the poles by about condition × 1e-16 × ‖A‖.
Eigen::VectorXcd ShiftedPoles(const ObserverModel& m, double shift);

struct KalmanGain {
  Eigen::MatrixXd gain;        ///< L = P·Cᵀ·R⁻¹, ns × 2
  Eigen::MatrixXd covariance;  ///< P, the stabilising solution of the filter Riccati equation
  double residual = 0.0;       ///< ‖A·P + P·Aᵀ − P·Cᵀ·R⁻¹·C·P + Q‖_F / ‖Q‖_F
  int iterations = 0;          ///< of the matrix-sign iteration
};

/// The steady-state Kalman–Bucy gain for process noise covariance Q (ns × ns, symmetric positive
/// semidefinite) and measurement noise covariance R (2 × 2, positive definite), through the
/// continuous algebraic Riccati equation A·P + P·Aᵀ − P·Cᵀ·R⁻¹·C·P + Q = 0, solved by the matrix
/// sign function of its Hamiltonian (Newton iteration with determinant scaling, Roberts' method).
/// Throws InputError for bad covariances, or when the iteration does not converge (an undetectable
/// mode on the imaginary axis).
KalmanGain SteadyStateKalmanGain(const ObserverModel& m, const Eigen::MatrixXd& q, const Eigen::Matrix2d& r);

/// Q with variance `torque_variance` (N·m)² on every speed state's torque input, scaled by 1/I² of
/// that lump (so it is the covariance of an unknown torque on each lump), and `angle_variance` on the
/// angle states (a small regularisation keeps P positive definite).
Eigen::MatrixXd TorqueProcessNoise(const ObserverModel& m, double torque_variance, double angle_variance);

struct ObserverAnalysis {
  Eigen::VectorXcd eigenvalues;  ///< of A − L·C, sorted by real part, largest first
  double max_real_part = 0.0;    ///< 1/s
  bool stable = false;           ///< every real part < 0
  double max_magnitude = 0.0;    ///< rad/s, the fastest mode (sets the integration step)
};

ObserverAnalysis AnalyseObserver(const ObserverModel& m, const Eigen::MatrixXd& l);

/// PlaceObserverPoles' promise checked on the placed gain's `analysis`: every target of `poles`
/// met to 1e-3 of its size (at least 1/s). With the eigenvector matrix near singular (targets far
/// from the string's modes, 1e4/s against a few rad/s) round-off leaves a pole where it was, and
/// the design would be reported as placed. Throws InputError naming the worst pole, its miss and
/// `condition` (PolePlacement::condition). Apart from the placement, so that its timing is the
/// design's alone.
void CheckPolesPlaced(const Eigen::VectorXcd& poles, const ObserverAnalysis& analysis, double condition);

}  // namespace derrick::estimators
