#pragma once

// What each subcommand prints on stdout after its "-> DIR" line: the results a user quotes, as
// compact tables (support/terminal_table.h), read from the job's own summary.json so that the
// terminal can never disagree with the file. report.md carries them too, with the rest.

#include <string>

#include <nlohmann/json.hpp>

namespace derrick::app {

/// Per case: each loop's ISE and RMSE (with units), the final hook position, the stick-slip
/// figures where the bit turns, the supervisor's transitions and the wall time.
std::string SimulateHeadline(const nlohmann::json& summary);

/// The solver's status, iterations and time; the gains (initial, tuned, bounds; a table per gain
/// set, or one row per set for a schedule); the ISE before and after per scenario (the first 12,
/// then the worst case).
std::string TuneHeadline(const nlohmann::json& summary);

/// Per observer order and method: whether it ran, the ISEs of bit speed, rock stiffness and torque
/// on bit, the cost per step.
std::string ObserversHeadline(const nlohmann::json& summary);

/// Per model: structure, status, and the fit % on each experiment with its role.
std::string IdentifyHeadline(const nlohmann::json& summary);

/// Per problem: status, the optimum WOB, rotary speed, ROP and cost per foot.
std::string OptimizeHeadline(const nlohmann::json& summary);

}  // namespace derrick::app
