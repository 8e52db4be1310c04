#include "derrick/identification/mimo_record.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "derrick/input_error.h"

namespace derrick::identification {

void ValidateMimoRecords(const std::vector<MimoRecord>& records, int inputs, int outputs, int min_samples,
                         const std::string& where) {
  if (records.empty()) throw InputError(where + ": no record given");
  for (size_t r = 0; r < records.size(); ++r) {
    const MimoRecord& rec = records[r];
    const std::string at = where + ", record " + std::to_string(r);
    if (static_cast<int>(rec.u.size()) != inputs || static_cast<int>(rec.y.size()) != outputs) {
      throw InputError(at + ": " + std::to_string(rec.u.size()) + " inputs and " + std::to_string(rec.y.size()) +
                       " outputs, expected " + std::to_string(inputs) + " and " + std::to_string(outputs));
    }
    const size_t n = rec.u.empty() ? 0 : rec.u[0].size();
    if (static_cast<int>(n) <= min_samples) {
      throw InputError(at + ": " + std::to_string(n) + " samples, expected more than " + std::to_string(min_samples));
    }
    for (const auto* channels : {&rec.u, &rec.y}) {
      for (const std::vector<double>& c : *channels) {
        if (c.size() != n) throw InputError(at + ": channels of different lengths");
        for (size_t t = 0; t < n; ++t) {
          if (!std::isfinite(c[t])) throw InputError(at + ", sample " + std::to_string(t) + ": not finite");
        }
      }
    }
  }
}

std::vector<MimoRecord> RecordsOf(const std::vector<std::vector<double>>& u, const std::vector<std::vector<double>>& y) {
  std::vector<MimoRecord> records(std::max(u.size(), y.size()));
  for (size_t e = 0; e < u.size(); ++e) records[e].u.push_back(u[e]);
  for (size_t e = 0; e < y.size(); ++e) records[e].y.push_back(y[e]);
  return records;
}

}  // namespace derrick::identification
