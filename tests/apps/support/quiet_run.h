#pragma once

// The run options of the app tests that check numbers, not terminal output or figures.

#include <filesystem>

#include "job/run_options.h"

namespace derrick::app::testing {

/// Quiet, no plots, into `out`.
inline RunOptions QuietInto(const std::filesystem::path& out) {
  RunOptions o;
  o.quiet = true;
  o.plots = PlotFormats::kNone;
  o.out_dir = out;
  return o;
}

}  // namespace derrick::app::testing
