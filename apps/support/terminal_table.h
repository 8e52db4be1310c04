#pragma once

// The compact table every subcommand prints on stdout after its "-> DIR" line: the headline
// results a user reads at a glance (the full set is in report.md and summary.json).

#include <string>
#include <vector>

namespace derrick::app {

/// Columns left-aligned (right-aligned where every cell is a number or "-"), each as wide as its widest cell (in characters: UTF-8 is counted by code
/// point, so "ω [rad/s]" lines up), two spaces between columns and before the first, a newline
/// after each row (no trailing blanks); the header row first. A row shorter than the header is padded with blanks.
std::string TerminalTable(const std::vector<std::string>& headers, const std::vector<std::vector<std::string>>& rows);

/// The number of code points of UTF-8 text (its width on a terminal, for the scripts derrick prints).
size_t DisplayWidth(const std::string& text);

}  // namespace derrick::app
