// derrick::core through its installed headers and library only: the inline helpers, and the two
// importers whose dependencies are private to the library (pugixml for WITSML, matio for .mat), so
// that the link interface of the static library is exercised at link and at run time.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <derrick/input_error.h>
#include <derrick/io/mat_reader.h>
#include <derrick/io/witsml_reader.h>
#include <derrick/scalar.h>

#include "check.h"

using consumer::Check;

namespace {

// A MAT v4 file (the simplest container matio reads: a 20-byte header per variable, then the
// column-major doubles), written here so that the test needs no data file and no matio of its own.
void WriteMatV4(const std::filesystem::path& path, const std::vector<std::pair<std::string, std::vector<double>>>& vars) {
  std::ofstream out(path, std::ios::binary);
  const auto put = [&](const void* data, size_t size) { out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size)); };
  for (const auto& [name, values] : vars) {
    // type MOPT: M = 0 little-endian / 1 big-endian, then double, full matrix.
    const std::int32_t header[5] = {std::endian::native == std::endian::little ? 0 : 1000,
                                    static_cast<std::int32_t>(values.size()), 1, 0,
                                    static_cast<std::int32_t>(name.size() + 1)};
    put(header, sizeof header);
    put(name.c_str(), name.size() + 1);
    put(values.data(), values.size() * sizeof(double));
  }
}

void CheckScalarHelpers() {
  // Exact comparisons: Sign returns exactly -1, 0 or +1, ValueOf returns its argument.
  Check(derrick::Sign(-2.5) == -1.0, "Sign(-2.5) == -1");
  Check(derrick::Sign(0.0) == 0.0, "Sign(0) == 0");
  Check(derrick::Sign(3.0) == 1.0, "Sign(3) == +1");
  Check(derrick::ValueOf(4.25) == 4.25, "ValueOf(4.25) == 4.25");
  try {
    throw derrick::InputError("job.toml:3: bad key");
  } catch (const derrick::InputError& e) {
    Check(std::string(e.what()) == "job.toml:3: bad key", "InputError keeps its message");
  }
}

void CheckWitsml() {
  // An elapsed-time log in ms with a WOB in kN: the reader converts both to SI, by a factor of
  // 1e-3 or 1e3, so the values are right to a few ulps (1e-12 relative).
  const char* xml = R"(<logs><log><name>L</name><indexType>elapsed time</indexType><indexCurve>T</indexCurve>
<logData><mnemonicList>T,WOB</mnemonicList><unitList>ms,kN</unitList>
<data>0,12.5</data><data>100,13</data><data>200,14.5</data></logData></log></logs>)";
  const std::vector<derrick::io::Dataset> logs = derrick::io::ParseWitsmlLogs(xml, "inline.xml");
  Check(logs.size() == 1 && logs[0].rows() == 3, "WITSML: one log of 3 rows");
  if (logs.size() != 1 || logs[0].rows() != 3) return;
  const derrick::io::Dataset& log = logs[0];
  Check(log.index_kind == derrick::io::IndexKind::kTime && log.index_unit == "s", "WITSML: a time index in s");
  Check(std::abs(log.index[2] - 0.2) < 1e-12, "WITSML: 200 ms is 0.2 s");
  const derrick::io::Channel& wob = log.Find("WOB");
  Check(wob.unit == "N" && std::abs(wob.values[2] - 14500.0) < 1e-12 * 14500.0, "WITSML: 14.5 kN is 14500 N");
}

void CheckMat() {
  const std::filesystem::path path = "core_consumer_v4.mat";  // in the working directory: run_consumer's scratch
  WriteMatV4(path, {{"t", {0.0, 0.5, 1.0, 1.5}}, {"wob", {1.0, 2.0, 3.0, 4.0}}});
  derrick::io::MatOptions options;
  options.index_variable = "t";
  options.units = {{"wob", "kN"}};
  try {
    const derrick::io::Dataset data = derrick::io::ReadMatDataset(path, options);
    Check(data.rows() == 4 && data.index_kind == derrick::io::IndexKind::kTime, ".mat: 4 rows indexed by time");
    Check(std::abs(data.sample_time - 0.5) < 1e-12, ".mat: the uniform sample time 0.5 s is inferred");
    const derrick::io::Channel& wob = data.Find("wob");
    Check(wob.unit == "N" && wob.values.size() == 4 && std::abs(wob.values[3] - 4000.0) < 1e-12 * 4000.0, ".mat: 4 kN is 4000 N");
  } catch (const derrick::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    Check(false, ".mat: the v4 file is read");
  }
  std::filesystem::remove(path);
}

}  // namespace

int main() {
  CheckScalarHelpers();
  CheckWitsml();
  CheckMat();
  return consumer::Finish("core_consumer");
}
