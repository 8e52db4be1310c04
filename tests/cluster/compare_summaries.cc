// compare_summaries A.json B.json: exit 0 when the two summaries hold the same values everywhere,
// bit for bit, but in the keys that differ between any two runs of one job (the clock and the
// timings) and the MPI launch's own "cluster" record; else exit 1 and print every difference.
// The MPI bit-identity tests (tests.cmake) compare a run without MPI with runs under mpirun.

#include <fstream>
#include <iostream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace {

const std::set<std::string> kVarying = {"created_utc", "wall_time_s", "elapsed_s", "evaluation_time_s",
                                        "linear_solver_time_s", "fit_time_s", "cluster"};

int Compare(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.type() != b.type()) {
    std::cout << path << ": " << a.dump() << " against " << b.dump() << "\n";
    return 1;
  }
  int differences = 0;
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (kVarying.count(key)) continue;
      if (!b.contains(key)) {
        std::cout << path << "/" << key << ": missing in the second\n";
        ++differences;
        continue;
      }
      differences += Compare(value, b.at(key), path + "/" + key);
    }
    for (const auto& [key, value] : b.items()) {
      if (!kVarying.count(key) && !a.contains(key)) {
        std::cout << path << "/" << key << ": missing in the first\n";
        ++differences;
      }
    }
  } else if (a.is_array()) {
    if (a.size() != b.size()) {
      std::cout << path << ": " << a.size() << " entries against " << b.size() << "\n";
      return 1;
    }
    for (size_t i = 0; i < a.size(); ++i) differences += Compare(a[i], b[i], path + "[" + std::to_string(i) + "]");
  } else if (a != b) {
    std::cout << path << ": " << a.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << " against "
              << b.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return 1;
  }
  return differences;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: compare_summaries A.json B.json\n";
    return 2;
  }
  nlohmann::json summaries[2];
  for (int i = 0; i < 2; ++i) {
    std::ifstream in(argv[i + 1]);
    if (!in) {
      std::cerr << "compare_summaries: cannot read " << argv[i + 1] << "\n";
      return 2;
    }
    summaries[i] = nlohmann::json::parse(in);
  }
  const int differences = Compare(summaries[0], summaries[1], "");
  if (differences > 0) std::cout << differences << " difference(s)\n";
  return differences == 0 ? 0 : 1;
}
