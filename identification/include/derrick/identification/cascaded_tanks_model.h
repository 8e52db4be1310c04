#pragma once

// The cascaded-tanks benchmark's physical model in C++ (the twin of the one written in
// examples/identify_cascaded_tanks_greybox.toml): two tanks with Torricelli outflow q = k·√h, the
// upper one overflowing at hmax (the fraction k5 of the excess falls into the lower one), the lower
// one at ymax, its level read with a sensor offset.
//
//   ḣ1 = k4·u − k1·√h1                     (≤ 0 once h1 ≥ hmax)
//   ḣ2 = k2·√h1 − k3·√h2 + k5·max(k4·u − k1·√h1, 0)·[h1 ≥ hmax]   (≤ 0 once h2 + offset ≥ ymax)
//   y  = h2 + offset
//
// States h1, h2 (V, the sensor's scale); input u (V, the pump voltage); parameters k1, k2, k3, k4,
// k5, hmax, ymax, offset. √ is taken of max(h, 0.001): its derivative at 0 is infinite.

#include <memory>

#include "derrick/identification/expression_model.h"
#include "derrick/identification/greybox_model.h"

namespace derrick::identification {

std::unique_ptr<GreyBoxModel> MakeCascadedTanksModel();

/// The same model as expressions, the text of examples/identify_cascaded_tanks_greybox.toml: what
/// a user writes in a job file, for the tests and the benchmark that compare the two.
ExpressionModelSpec CascadedTanksExpressions();

}  // namespace derrick::identification
