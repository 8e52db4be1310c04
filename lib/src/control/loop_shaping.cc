#include "derrick/control/loop_shaping.h"

#include <sstream>

namespace derrick::control {

LoopShapingParams<double> FieldVerticalLoopShaping() {
  LoopShapingParams<double> p;
  p.m = 2;
  p.n = 1;
  p.wc = 800.0;
  p.k1 = 2.0;
  p.k2 = 2.0;
  p.u_max = 1e5;
  return p;
}

LoopShapingParams<double> FieldRotationalLoopShaping() {
  LoopShapingParams<double> p;
  p.m = 1;
  p.n = 1;
  p.wc = 1000.0;
  p.k1 = 10.0;
  p.k2 = 10.0;
  p.u_max = 1e5;
  return p;
}

LoopShapingParams<double> PrototypeLoopShaping() {
  LoopShapingParams<double> p;
  p.m = 2;
  p.n = 1;
  p.wc = 0.1;
  p.k1 = 50.0;
  p.k2 = 40.0;
  p.u_max = 15.0;
  return p;
}

LoopShapingParams<double> PrototypeSimulatedLoopShaping(double wc) {
  LoopShapingParams<double> p = FieldVerticalLoopShaping();
  p.wc = wc;
  p.u_max = 15.0;
  ValidateLoopShapingParams(p);
  return p;
}

lti::TransferFunction VerticalDesignPlant(double equivalent_mass, double mud_friction) {
  if (!(equivalent_mass > 0.0) || !(mud_friction >= 0.0)) {
    std::ostringstream msg;
    msg << "vertical design plant (5.31): M = " << equivalent_mass << " kg, Kf = " << mud_friction
        << " N.s/m, expected M > 0 and Kf >= 0";
    throw InputError(msg.str());
  }
  return lti::TransferFunction(lti::Coefficients({-1.0}), lti::Coefficients({equivalent_mass, mud_friction}));
}

lti::TransferFunction RotationalDesignPlant(double inertia, double damping, double stiffness) {
  if (!(inertia > 0.0) || !(damping >= 0.0) || !(stiffness >= 0.0)) {
    std::ostringstream msg;
    msg << "rotational design plant (5.35): I = " << inertia << " kg.m2, c = " << damping << " N.m.s/rad, k = "
        << stiffness << " N.m/rad, expected I > 0 and c, k >= 0";
    throw InputError(msg.str());
  }
  return lti::TransferFunction(lti::Coefficients({1.0, 0.0}), lti::Coefficients({inertia, damping, stiffness}));
}

lti::TransferFunction PrototypeStf1C1() {
  return lti::TransferFunction(lti::Coefficients({2.657e-7, 6.697e-13}), lti::Coefficients({1.0, 1.582e-3, 1.918e-7}));
}

lti::TransferFunction PrototypeStf1C2() {
  return lti::TransferFunction(lti::Coefficients({-2.935e-6, 1.834e-8}), lti::Coefficients({1.0, 3.974e-2, 9.968e-5}));
}

lti::TransferFunction LoopShapeTarget(const LoopShapingParams<double>& p) {
  Eigen::VectorXd num, den;
  LoopShapeTarget<double>(p, &num, &den);
  return lti::TransferFunction(num, den);
}

lti::TransferFunction LoopShapingCompensator(const LoopShapingParams<double>& p, const lti::TransferFunction& plant) {
  Eigen::VectorXd num, den;
  LoopShapingCompensator<double>(p, plant, &num, &den);
  return lti::TransferFunction(num, den);
}

// The double instantiation of the header's extern template.
template class LoopShapingController<double>;

}  // namespace derrick::control
