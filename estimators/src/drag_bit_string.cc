#include "derrick/estimators/drag_bit_string.h"

namespace derrick::estimators {

double DragBitTorque(const RockStiffnessParams& bit, double wob, double rop, double bit_speed, double stiffness) {
  if (!DragBitCuts(bit, rop, bit_speed)) return bit.bit_radius * wob / (2.0 * bit.xi);
  return std::numbers::pi * bit.bit_radius * bit.bit_radius * rop * stiffness / bit_speed;
}

Eigen::MatrixXd DragBitJacobian(const DragBitString<double>& f, const Eigen::VectorXd& z, double rop) {
  const int ns = f.num_states() - 1;
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(ns + 1, ns + 1);
  j.topLeftCorner(ns, ns) = Eigen::MatrixXd(f.a);
  const double wb = z(ns - 1);
  if (DragBitCuts(f.bit, rop, wb)) {
    const double c = std::numbers::pi * f.bit.bit_radius * f.bit.bit_radius * rop;
    // −e_bit·c·ε/ωb: ∂/∂ωb = +e_bit·c·ε/ωb², ∂/∂ε = −e_bit·c/ωb.
    j.block(0, ns - 1, ns, 1) += f.e_bit * (c * z(ns) / (wb * wb));
    j.block(0, ns, ns, 1) = -f.e_bit * (c / wb);
  }
  return j;
}

}  // namespace derrick::estimators
