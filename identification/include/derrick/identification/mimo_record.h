#pragma once

#include <string>
#include <vector>

namespace derrick::identification {

/// One multi-input, multi-output record: u[i][t] for input i, y[j][t] for output j, all of one
/// length, sampled together.
struct MimoRecord {
  std::vector<std::vector<double>> u, y;
  int samples() const { return u.empty() ? 0 : static_cast<int>(u[0].size()); }
};

/// Throws InputError (naming `where` and the record) unless every record has `inputs` input and
/// `outputs` output channels of one common length > min_samples, all finite.
void ValidateMimoRecords(const std::vector<MimoRecord>& records, int inputs, int outputs, int min_samples,
                         const std::string& where);

/// Single-input, single-output experiments (u[e], y[e]) as records of one input and one output: how
/// the single-channel entry points of the fits reach their multi-channel implementation. Copies the
/// data; an unpaired experiment (u and y of different counts) becomes a record without the missing
/// channel, which ValidateMimoRecords refuses.
std::vector<MimoRecord> RecordsOf(const std::vector<std::vector<double>>& u, const std::vector<std::vector<double>>& y);

}  // namespace derrick::identification
