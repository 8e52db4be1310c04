#pragma once

// The figures `derrick simulate` draws for its [[output.plot]] requests, built from the cases' logs
// and rendered by the job (OutputDirectory::Plot). What a request does not say, they add, because
// a reader of the figure needs it to read the curves:
// - a reference or a command (hook_speed_reference, drawworks_command) dashed, on top of the
//   signal that follows it, and the difference of the two in a lower panel;
// - the levels the [supervisor] holds a signal to, as labelled dashed lines: on a WOB figure the
//   WOB limit (wob_limiter) and the WOB set-point (autonomous WOB modes), on a hook-position figure
//   the travel stations near the hook's travel;
// - signals of two dimensions (WOB in N, bit torque in N.m) on two y axes, each with its unit;
// - the friction phase on a fixed 0 ... 2 scale with the phases named, so a constant one is not
//   drawn on the frame;
// - where a start-up transient sets the scale (a spike 100 times the rest), a second figure
//   "<file>_steady" from kSteadyFrom (or [analysis] from, if later), said in its title.

#include <string>
#include <vector>

#include "derrick/loop/case_loop.h"
#include "job/simulate_spec.h"
#include "support/plot.h"

namespace derrick::app {

/// One figure: its file base name (without extension) and its specification.
struct SimulateFigure {
  std::string base;
  PlotSpec spec;
};

/// Where the zoom on the steady part of a run starts, at the earliest: the start-up transients of
/// the examples (a string at rest meeting its first torque) are over by then.
inline constexpr double kSteadyFrom = 0.5;  // s

/// The figures of request `p` over `results` (one per case, in order): with overlay_cases one
/// figure across the cases (none for a single case), plus, when there are three or more, one per
/// case and "<file>_error_by_case": each case's tracking error in a panel of its own, each on its
/// own scale with its RMS beside it (where the signal has a reference); otherwise one per case. Each may be followed by its "_steady" zoom. Signals that a case
/// did not log are left out of its figure. `spec` supplies the supervisor's levels and [analysis] from.
std::vector<SimulateFigure> SimulateFigures(const SimulateSpec& spec, const PlotRequest& p,
                                            const std::vector<loop::CaseResult>& results);

/// With two or more cases (compared controllers, section counts, pipe counts): per closed loop, the
/// ISE (5.83) of every case on one axis, the cases named under it (CategoryFigure: logarithmic
/// when they span a decade): Table 9.1's ranking at a glance, where the response overlay has six curves on one
/// another. None for a single case. Files kHookIseByCaseFile and kTopDriveIseByCaseFile (simulate_spec.h).
/// `outside_envelope[i]`: case i left the rig's envelope (a command pinned at its limit, an
/// overspeed: the job's envelope warnings), drawn apart, so that a saturated loop's ISE does not
/// read as a good one.
std::vector<SimulateFigure> CaseMeasureFigures(const std::vector<loop::CaseResult>& results,
                                               const std::vector<bool>& outside_envelope);

/// The rig's speed limit `log` went past (the drawworks' max_hook_speed for hook_speed, the top
/// drive's max_rotary_speed for top_drive_speed; nothing otherwise), as the grey dashed lines the
/// full-run figures draw, across [t0, t1] in `unit`: for a figure of a window of the run.
std::vector<PlotSeries> EnvelopeLines(const SimulateSpec& spec, const std::string& signal, const sim::SignalLog& log,
                                      const std::string& unit, double t0, double t1, PlotAxis axis);

}  // namespace derrick::app
