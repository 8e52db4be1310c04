#pragma once

// A nonlinear model of `derrick identify` (NARX, nonlinear state space, Hammerstein–Wiener,
// Wiener–Hammerstein) as the plant of the vertical loop: `derrick tune` and a closed-loop
// `derrick simulate` on [plant] type = "identified" (issue 17, item 5). An OE model keeps its
// continuous form (ReadSpeedModel, model::LinearSpeedPlant); every other model runs at its own
// sample time in model::SampledSpeedPlant.

#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "derrick/model/sampled_speed_plant.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::app {

struct SampledSpeedModel {
  double sample_time = 0;  ///< s
  /// The model from rest, one per simulation. The functions keep the model alive; a stepper reads
  /// it by reference, so the functions (the tune's or simulate's setup) outlive every simulation.
  std::function<std::unique_ptr<model::SampledModel<double>>()> start;
  std::function<std::unique_ptr<model::SampledModel<solvers::TuningJet>>()> start_jet;
};

/// Whether model `name` of the file is an OE model (the linear, continuous path). InputError naming
/// the file when the entry cannot be read.
bool IsOeModel(const std::filesystem::path& path, const std::string& name);

/// Model `name` of the file as a sampled plant: from a drawworks torque (N.m) to the hook speed
/// (m/s), one input and one output, its output one sample behind its input at least. InputError
/// naming the file and the model otherwise (with the reason: units, channels, feedthrough).
SampledSpeedModel ReadSampledSpeedModel(const std::filesystem::path& path, const std::string& name);

}  // namespace derrick::app
