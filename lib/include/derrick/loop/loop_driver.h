#pragma once

// What drives a loop::ClosedLoop (closed_loop.h): the plant's exogenous inputs and the loops' references.

#include <concepts>
#include <optional>

#include "derrick/loop/controller_config.h"

namespace derrick::loop {

/// A driver sets the plant's exogenous inputs every plant step, acts before each controller sample
/// and gives each loop its reference (and the reference's own rate, when it has one).
template <class D, class Plant>
concept LoopDriver = requires(D d, const D cd, double t, const typename Plant::State& x, typename Plant::Input& u,
                              LoopKind kind) {
  d.Exogenous(t, u);
  d.BeforeSample(t, x, u);
  { cd.Reference(kind) } -> std::convertible_to<double>;
  { cd.ReferenceRate(kind) } -> std::convertible_to<std::optional<double>>;
};

}  // namespace derrick::loop
