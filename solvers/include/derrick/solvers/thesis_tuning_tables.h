#pragma once

#include <string>
#include <vector>

#include "derrick/solvers/bounded_parameter.h"

namespace derrick::solvers {

/// The thesis's tuning tables as BoundedParameter rows (initial value, bounds, scale), named by the
/// controller keys of a job file (po io do no pi ii di ni; p i d n omega0; wc; lambda eta):
///   "appendix_b"  vertical, field rig: cpid, adrc, lsc, fel2, smc (and fel1, see below);
///   "appendix_c"  rotational, field rig: cpid, adrc (the text ends inside this table: the ADRC's
///                 D, N and ω0 have no printed scale, so 1 % of the initial magnitude is used);
///   "table_10_2"  the prototype: cpid, adrc, lsc, fel2, smc (and fel1).
/// Decoded in ../shared/thesis/parameters.md. Two printed rows are repaired there and here: Appendix
/// B's Io bounds are printed −854733000/−854732000, ten times the initial −85473222 (a dropped
/// digit), and Table 10.2's optimised Do lies outside its printed bounds (only the optimised column
/// is affected, which this table does not carry).
/// FEL1's rows (P, D, N vertically; P, I, D, N on the prototype) describe a single PID under the
/// network; derrick's FEL1 puts the network over the CPID (5.1.4). On the prototype its rows map to
/// the CPID's outer loop (po, io, do, no), whose scale they share; vertically the printed P =
/// −67032425 is 100 times the CPID's Po and saturates from the first sample, so "appendix_b" gives
/// FEL1 the CPID's own outer rows (po, do, no).
/// Throws InputError for an unknown table or a controller the table does not list.
std::vector<BoundedParameter> ThesisTuningTable(const std::string& table, const std::string& controller);

}  // namespace derrick::solvers
