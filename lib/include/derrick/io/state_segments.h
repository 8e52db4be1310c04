#pragma once

// Segments of a log by rig state: a rig-state file (one integer code per data row, as the SPE
// DSATS data's RigStatesForSampleData1.txt: 8 tripping in, 9 tripping out, ...) and the runs of
// consecutive rows whose code is one of the wanted ones, for fitting a model on, say, every
// tripping segment of a record.

#include <cstddef>
#include <filesystem>
#include <utility>
#include <vector>

namespace derrick::io {

/// One integer per non-blank line. Throws InputError naming the file and line for anything else.
std::vector<long> ReadStateCodes(const std::filesystem::path& path);

/// The runs [first, last] (rows, inclusive) of consecutive codes in `wanted`, at least
/// `min_rows` long, in order.
std::vector<std::pair<std::size_t, std::size_t>> StateRuns(const std::vector<long>& codes,
                                                            const std::vector<long>& wanted, std::size_t min_rows);

}  // namespace derrick::io
