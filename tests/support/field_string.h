#pragma once

// The observer model of the field rig's string that the estimator tests run on: 100 pipes in the
// physical convention (as the stick-slip scenarios), equal inertia split, order 2·elements + 2.

#include "derrick/estimators/observer_model.h"
#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_string.h"

namespace derrick::testing {

inline estimators::ObserverModel FieldString(int elements) {
  const model::RigParams p = model::FieldRig();
  const model::StringCoefficients s = model::ComputeStringCoefficients(p, 100.0, elements, model::StringConvention::kPhysical,
                                                                       model::InertiaSplit::kEqual);
  return estimators::MakeObserverModel(model::MakeTorsionalParams<double>(s, p), elements);
}

}  // namespace derrick::testing
