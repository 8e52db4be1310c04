#pragma once

// The model that the joint estimators of [string state, rock stiffness] share (JointBitEstimator,
// MovingHorizonEstimator): the linear string of ObserverModel (7.6) with the bit law's torque
// (drag_bit_law.h: the thesis's cutting torque (3.25) by default, or the plant's slip law) as its
// bit torque, and the rock stiffness ε as a constant state,
//
//   ẋ = A·x + B·Tm − e_bit·Tb(v, ωb, ε),   ε̇ = 0,   W = W(v, ωb, ε)
//   (for (3.25): Tb = π·Rb²·v·ε/ωb and W = Rb·ξ·ε·d = 2π·Rb·ξ·v·ε/ωb, d = 2π·v/ωb),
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

#include "derrick/estimators/drag_bit_law.h"
#include "derrick/estimators/observer_model.h"
#include "derrick/scalar.h"

namespace derrick::estimators {

/// (7.15) T̂ = π·Rb²·v·ε̂/ω̂b while the bit cuts (the law's Tb, DragBitLoad, for the plant's form),
/// else the torque the measured weight implies, Rb·W/(2ξ) (no cutting model applies).
double DragBitTorque(const DragBitLaw& law, double wob, double rop, double bit_speed, double stiffness);

template <typename T>
struct DragBitString {
  using State = VectorX<T>;
  struct Input {
    T motor_torque;
    double rop;
  };

  DragBitString(const ObserverModel& model, const DragBitLaw& bit)
      : a(model.a.cast<T>()),
        b(model.b.cast<T>()),
        e_bit(model.e_bit.cast<T>()),
        bit(bit) {}

  Eigen::SparseMatrix<T> a;
  State b, e_bit;
  DragBitLaw bit;

  int num_states() const { return static_cast<int>(b.size()) + 1; }

  void CalcDerivatives(const State& z, const Input& u, State& dz) const {
    const int ns = num_states() - 1;
    dz.head(ns).noalias() = a * z.head(ns);
    dz.head(ns) += b * u.motor_torque;
    const T& wb = z(ns - 1);
    if (DragBitCuts(bit, u.rop, wb)) {
      dz.head(ns) -= e_bit * DragBitLoad(bit, u.rop, wb, z(ns));
    } else if (bit.form == DragBitLaw::Form::kPlantSlip) {
      dz.head(ns) -= e_bit * (T(bit.bit_damping) * wb);  // the plant's cb·ωb (3.56), cutting or not
    }
    dz(ns) = T(0.0);
  }
};

/// ∂/∂ωb and ∂/∂ε of the law's Tb or W at (v, ωb, ε) while the bit cuts (by a 2-direction Jet).
struct BitTermPartials {
  double bit_speed, stiffness;
};
BitTermPartials DragBitLoadPartials(const DragBitLaw& law, double rop, double bit_speed, double stiffness);
BitTermPartials DragBitWeightPartials(const DragBitLaw& law, double rop, double bit_speed, double stiffness);

/// ∂ż/∂z of DragBitString<double> without lump torques, at z.
Eigen::MatrixXd DragBitJacobian(const DragBitString<double>& f, const Eigen::VectorXd& z, double rop);

}  // namespace derrick::estimators
