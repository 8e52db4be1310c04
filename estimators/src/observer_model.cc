#include "derrick/estimators/observer_model.h"

namespace derrick::estimators {

ObserverModel MakeObserverModel(const model::TorsionalParams<double>& params, int elements) {
  const model::TorsionalLinearModel lin = model::MakeTorsionalLinearModel(params, elements, /*include_viscous=*/true);
  ObserverModel m;
  m.a = lin.a;
  m.b = lin.b;
  m.e_bit = lin.e_bit;
  m.c = Eigen::MatrixXd::Zero(2, m.num_states());
  m.c(0, 0) = 1.0;  // φr
  m.c(1, 1) = 1.0;  // ωr
  m.inertia = Eigen::VectorXd::Constant(elements + 1, params.ik);
  m.inertia(0) = params.ir;
  m.inertia(elements) = params.ib;
  return m;
}

Eigen::MatrixXd ObserverMatrix(const ObserverModel& m, const Eigen::MatrixXd& l) {
  return Eigen::MatrixXd(m.a) - l * m.c;
}

}  // namespace derrick::estimators
