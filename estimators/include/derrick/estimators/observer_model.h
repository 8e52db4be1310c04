#pragma once

// The model a bit-speed observer is built on (7.6)–(7.9): the linear n-element torsional string
// ẋ = A·x + B·Tm (lib/model's MakeTorsionalLinearModel, viscous terms included), measured at the
// surface, y = C·x = [φr, ωr] (x1 and x2 of (7.8)). The state has 2n + 2 entries, [φr ωr φ1 ω1 … φb ωb];
// the bit speed is the last.

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "derrick/model/torsional_string.h"

namespace derrick::estimators {

struct ObserverModel {
  Eigen::SparseMatrix<double> a;  ///< ns × ns, ns = 2n + 2
  Eigen::VectorXd b;              ///< Tm column
  Eigen::VectorXd e_bit;          ///< external bit-torque column (not used by (7.9); kept for estimators that use it)
  Eigen::MatrixXd c;              ///< 2 × ns: rows select φr and ωr
  Eigen::VectorXd inertia;        ///< kg·m², per lump (n + 1): Ir, Ik …, Ib
  int num_states() const { return static_cast<int>(b.size()); }
  int bit_speed_index() const { return num_states() - 1; }
};

/// From the string's parameters, for `elements` = n ≥ 1 elements (order 2n + 2).
ObserverModel MakeObserverModel(const model::TorsionalParams<double>& params, int elements);

/// A − L·C as a dense matrix (for eigenvalues), L of size ns × 2.
Eigen::MatrixXd ObserverMatrix(const ObserverModel& m, const Eigen::MatrixXd& l);

}  // namespace derrick::estimators
