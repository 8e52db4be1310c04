#pragma once

// JSON has no NaN or infinity: nlohmann writes them as null, so a number that crosses a process
// boundary as JSON text (a sweep case's collected numbers, from the MPI rank that ran it to rank 0)
// would come back as "missing" where the run without MPI has NaN. For such messages, every
// non-finite number travels as {"non_finite": "nan" | "inf" | "-inf"} and is turned back into the
// double; finite numbers already round-trip exactly (nlohmann writes the shortest text that reads
// back to the same double).

#include <nlohmann/json.hpp>

namespace derrick::app {

/// `v` with every non-finite number (at any depth) replaced by its tagged object.
nlohmann::json EncodeNonFinite(const nlohmann::json& v);
/// The inverse: every tagged object (at any depth) back to its double.
nlohmann::json DecodeNonFinite(const nlohmann::json& v);

}  // namespace derrick::app
