#pragma once

#include <algorithm>

#include "derrick/model/rig_params.h"
#include "derrick/model/torsional_plant.h"

namespace derrick::model {

/// A rig as a job sets it up: its constants, the pipes on the hook (in the string) and the string's
/// modelling choices. Every subcommand and every closed loop of lib/loop starts from one.
struct RigConfig {
  RigParams params;
  double pipes = 100;
  StringConvention convention = StringConvention::kThesis;
  InertiaSplit split = InertiaSplit::kEqual;
};

/// The string options of a plant with `sections` lumps (n = sections − 1 elements) on this rig, with
/// at least one pipe, as (3.39) divides by NP·LP.
inline StringOptions StringOptionsFor(const RigConfig& rig, int sections) {
  StringOptions o;
  o.pipes = std::max(1.0, rig.pipes);
  o.elements = sections - 1;
  o.convention = rig.convention;
  o.split = rig.split;
  return o;
}

}  // namespace derrick::model
