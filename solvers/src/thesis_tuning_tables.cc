#include "derrick/solvers/thesis_tuning_tables.h"

#include <cmath>

#include "derrick/input_error.h"

namespace derrick::solvers {
namespace {

using Rows = std::vector<BoundedParameter>;

Rows AppendixB(const std::string& c) {
  if (c == "cpid") {
    return {{"po", -667795, -667800, -667700, 2},      {"io", -85473222, -85473300, -85473200, 2},
            {"do", -1074, -1100, -1050, 1},            {"no", 2845, 2800, 2900, 2},
            {"pi", 107, 100, 150, 1},                  {"ii", 641860, 641800, 641900, 2},
            {"di", -0.0014, -0.1, -0.001, 0.01},       {"ni", 23788, 23700, 23800, 2}};
  }
  if (c == "adrc" || c == "fel2") {
    Rows r = {{"p", -667, -700, -600, 2}, {"d", -107, -150, -100, 1}, {"n", 2844, 2800, 2900, 2}};
    if (c == "adrc") r.push_back({"omega0", 48.4, 10, 300, 1});
    return r;
  }
  if (c == "lsc") return {{"wc", 800, 200, 1600, 10}};
  if (c == "fel1") {
    // The CPID base's outer rows (see the header): the printed FEL1 P = −67032425 is a single PID's,
    // 100 times the CPID's Po, and it saturates the CPID-based FEL1 from the first sample.
    Rows cpid = AppendixB("cpid");
    return {cpid[0], cpid[2], cpid[3]};
  }
  if (c == "smc") return {{"lambda", 2500, 2000, 4000, 200}, {"eta", 2.5, 2, 4, 0.04}};
  return {};
}

Rows AppendixC(const std::string& c) {
  if (c == "cpid") {
    return {{"po", 1000000, 999500, 1000500, 20}, {"io", 2944380, 2944000, 2945000, 20},
            {"do", -10020, -10100, -10000, 2},    {"no", 23.8, 20, 30, 1},
            {"pi", 1, 0.5, 1.5, 0.1},             {"ii", 1, 0.5, 1.5, 0.1},
            {"di", 0, -0.5, 0.5, 0.1},            {"ni", 100, 50, 150, 2}};
  }
  if (c == "adrc") {
    return {{"p", 716129.5, 715000, 717000, 40},
            {"i", 2944388.4, 2944000, 2945000, 20},
            {"d", -20021.5, -20100, -20000, 0.01 * 20021.5},
            {"n", 23.8, 20, 30, 0.01 * 23.8},
            {"omega0", 48, 10, 300, 0.01 * 48}};
  }
  return {};
}

Rows Table10_2(const std::string& c) {
  if (c == "cpid") {
    return {{"po", -10, -15, -5, 1},         {"io", -300000, -310000, -290000, 20}, {"do", -8000, -8500, -7500, 2},
            {"no", 5, 4, 8, 0.2},            {"pi", 0.02, 0.02, 0.022, 0.0005},     {"ii", 0.25, 0.24, 0.26, 0.005},
            {"di", 0.3, 0.1, 0.5, 0.05},     {"ni", 1, 0.9, 1.1, 0.05}};
  }
  if (c == "adrc") {
    return {{"p", -10, -15, -5, 1}, {"d", -8000, -8500, -7500, 4}, {"n", 1.5, 1, 10, 0.5}, {"omega0", 19.3, 15, 25, 0.1}};
  }
  if (c == "lsc") return {{"wc", 280, 200, 800, 10}};
  if (c == "fel1") {
    return {{"po", -10, -15, -5, 1}, {"io", -300000, -310000, -290000, 20}, {"do", -2200, -2300, -2100, 4},
            {"no", 1.5, 1, 5, 0.1}};
  }
  if (c == "fel2") return {{"p", -10, -15, -5, 1}, {"d", -8000, -8500, -7500, 4}, {"n", 1.5, 1, 5, 0.2}};
  if (c == "smc") return {{"lambda", 25, 15, 35, 0.1}, {"eta", -10, -15, -5, 1}};
  return {};
}

}  // namespace

std::vector<BoundedParameter> ThesisTuningTable(const std::string& table, const std::string& controller) {
  Rows rows;
  if (table == "appendix_b") rows = AppendixB(controller);
  else if (table == "appendix_c") rows = AppendixC(controller);
  else if (table == "table_10_2") rows = Table10_2(controller);
  else throw InputError("unknown tuning table '" + table + "' (expected appendix_b, appendix_c or table_10_2)");
  if (rows.empty()) throw InputError("the thesis's " + table + " lists no '" + controller + "' row");
  return rows;
}

}  // namespace derrick::solvers
