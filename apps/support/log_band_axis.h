#pragma once

// The log-scaled axis of a response drawn with a band about it (a Bode magnitude with its 95 %
// bounds): the axis range, and the band's lower edge where the axis cannot show it.

#include <optional>
#include <utility>
#include <vector>

namespace derrick::app {

struct LogBandAxis {
  std::optional<std::pair<double, double>> range;  ///< the y range; none: the plotter's own
  bool peak_cut = false;        ///< a spike above 1e6 x the lowest value is cut off the axis
  bool lower_clipped = false;   ///< part of the lower edge was moved to the frame's bottom
};

/// Chooses the axis for `centre` with the band [lower, upper] and clips `lower` to it:
/// - a spike of many decades (a pole next to the unit circle) would flatten the rest: with the
///   highest value above 1e6 x the lowest, the axis runs from a third of the lowest to 1000 x the
///   median (peak_cut);
/// - otherwise the axis ends a decade below the lowest value of `centre` (a lower edge heading for
///   0 ran it five decades down) and at twice the band's top;
/// - a lower edge at or below 0, or below the axis, has no place on it and vanished there, which
///   read as the band closing: it runs along the frame's bottom (lower_clipped), the frame's bottom
///   being, where `centre` has no positive value to set the axis, the lowest positive value of
///   `lower` or a tenth of `centre`'s.
/// Non-finite entries of `lower` (a break between line pieces) are left as they are.
LogBandAxis FitLogBandAxis(const std::vector<double>& centre, std::vector<double>& lower, const std::vector<double>& upper);

}  // namespace derrick::app
