#pragma once

// The model that the joint estimators of [string state, rock stiffness] share (JointBitEstimator,
// MovingHorizonEstimator): the linear string of ObserverModel (7.6) with the drag-bit cutting torque
// (3.25) as its bit torque, and the rock stiffness ε as a constant state,
//
//   ẋ = A·x + B·Tm − e_bit·π·Rb²·v·ε/ωb,   ε̇ = 0,
//   W = Rb·ξ·ε·d = 2π·Rb·ξ·v·ε/ωb   (the weight on bit it implies, d = 2π·v/ωb),
//
// with z = [x, ε]. The process noise (unknown torques on the lumps, TorqueProcessNoise) is not in
// the mean: the EKF carries it in its covariance, the MHE as decision variables.
// While v ≤ 0 or |ωb| < min_bit_speed the bit does not cut: d = 2πv/ωb is not defined, the bit
// term and the W measurement are dropped, and ε is unobservable.
//
// DragBitString<T> is a plant of sim::Rk4 (its Plant concept) for any scalar T (double for the EKF,
// a Jet for the MHE's least-squares residual). The string's matrices are cast to T once, at
// construction; CalcDerivatives does not allocate.

#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "derrick/estimators/observer_model.h"
#include "derrick/estimators/rock_stiffness_estimator.h"
#include "derrick/scalar.h"

namespace derrick::estimators {

/// Whether the drag bit cuts: v > 0 and |ωb| ≥ min_bit_speed (the branch is taken on the value of
/// ωb, so a Jet sees the cutting or the non-cutting model, not a blend).
template <typename T>
bool DragBitCuts(const RockStiffnessParams& bit, double rop, const T& bit_speed) {
  return rop > 0.0 && std::abs(ValueOf(bit_speed)) >= bit.min_bit_speed;
}

/// (3.25) the weight on bit of the cutting bit, W = 2π·Rb·ξ·v·ε/ωb (N).
template <typename T>
T DragBitWeight(const RockStiffnessParams& bit, double rop, const T& bit_speed, const T& stiffness) {
  return T(2.0 * std::numbers::pi * bit.bit_radius * bit.xi * rop) * stiffness / bit_speed;
}

/// (7.15) T̂ = π·Rb²·v·ε̂/ω̂b while the bit cuts, else the torque the measured weight implies,
/// Rb·W/(2ξ) (no cutting model applies).
double DragBitTorque(const RockStiffnessParams& bit, double wob, double rop, double bit_speed, double stiffness);

template <typename T>
struct DragBitString {
  using State = VectorX<T>;
  struct Input {
    T motor_torque;
    double rop;
  };

  DragBitString(const ObserverModel& model, const RockStiffnessParams& bit)
      : a(model.a.cast<T>()),
        b(model.b.cast<T>()),
        e_bit(model.e_bit.cast<T>()),
        bit(bit) {}

  Eigen::SparseMatrix<T> a;
  State b, e_bit;
  RockStiffnessParams bit;

  int num_states() const { return static_cast<int>(b.size()) + 1; }

  void CalcDerivatives(const State& z, const Input& u, State& dz) const {
    const int ns = num_states() - 1;
    dz.head(ns).noalias() = a * z.head(ns);
    dz.head(ns) += b * u.motor_torque;
    const T& wb = z(ns - 1);
    if (DragBitCuts(bit, u.rop, wb)) {
      dz.head(ns) -= e_bit * (T(std::numbers::pi * bit.bit_radius * bit.bit_radius * u.rop) * z(ns) / wb);
    }
    dz(ns) = T(0.0);
  }
};

/// ∂ż/∂z of DragBitString<double> without lump torques, at z.
Eigen::MatrixXd DragBitJacobian(const DragBitString<double>& f, const Eigen::VectorXd& z, double rop);

}  // namespace derrick::estimators
