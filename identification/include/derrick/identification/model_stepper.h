#pragma once

// The identified nonlinear models run one sample at a time (model::SampledModel), so that a
// controller can be closed around them: `derrick tune` and a closed-loop `derrick simulate` on a
// NARX, nonlinear state-space, Hammerstein–Wiener or Wiener–Hammerstein model (issue 17, item 5;
// the plant is model::SampledSpeedPlant). Each stepper holds the model's history (lagged outputs and
// inputs, or its state) from rest, as the model's own Simulate(model, u) starts: fed the same
// inputs it gives the same outputs, bit for bit (tests/identification/model_stepper_test.cc).
//
// T is the signals' scalar: double, or solvers::TuningJet where a tune differentiates the loop
// (the model's coefficients are constants then). Instantiated for those two in model_stepper.cc.

#include <memory>
#include <string>

#include "derrick/identification/hammerstein_wiener.h"
#include "derrick/identification/narx_model.h"
#include "derrick/identification/nonlinear_state_space.h"
#include "derrick/identification/wiener_hammerstein.h"
#include "derrick/model/sampled_speed_plant.h"

namespace derrick::identification {

/// Why the model cannot be the plant of a sampled loop, or "" if it can: its output at instant k
/// must not depend on its input at k (a delay of at least one sample), or the controller that
/// computes u(k) from y(k) would form an algebraic loop; a state-space model must be SISO.
std::string WhyNotSampledPlant(const NarxModel& model);
std::string WhyNotSampledPlant(const HammersteinWienerModel& model);
std::string WhyNotSampledPlant(const WienerHammersteinModel& model);
std::string WhyNotSampledPlant(const NonlinearStateSpaceModel& model);

/// The model from rest, one sample at a time. The model must outlive the stepper and pass
/// WhyNotSampledPlant (InternalError otherwise: the caller checks first).
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const NarxModel& model);
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const HammersteinWienerModel& model);
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const WienerHammersteinModel& model);
template <typename T>
std::unique_ptr<model::SampledModel<T>> StartSampled(const NonlinearStateSpaceModel& model);

}  // namespace derrick::identification
