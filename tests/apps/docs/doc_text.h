#pragma once

// What the tests that check the docs' quoted numbers share: the docs' way of writing a number and
// the text of a file of the repository.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace derrick::app::testing {

/// 3 significant digits as the docs write them: 1.63e-5 (no leading zeros in the exponent).
inline std::string DocNumber(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", x);
  std::string t(buf);
  const size_t e = t.find('e');
  std::string mant = t.substr(0, e), exp = t.substr(e + 1);
  const bool negative = exp[0] == '-';
  exp = exp.substr(1);
  while (exp.size() > 1 && exp[0] == '0') exp.erase(exp.begin());
  return mant + "e" + (negative ? "-" : "") + exp;
}

/// The text of `relative` below the repository root.
inline std::string RepositoryText(const std::string& relative) {
  std::ifstream in(std::filesystem::path(DERRICK_SOURCE_DIR) / relative);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace derrick::app::testing
