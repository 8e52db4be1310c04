// The terminal headlines read summary.json: what they print is the file's numbers, and a figure
// the summary does not have is "-", never a made-up value.

#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "job/headline.h"
#include "support/terminal_table.h"

namespace derrick::app {
namespace {

using json = nlohmann::json;

TEST_CASE("the tune headline shows the gains and each metric before and after, in the thesis's order", "[app]") {
  const json s = {
      {"solver", {{"status", "converged"}, {"iterations", 3}, {"wall_time_s", 0.25}, {"method", "bounded_lm"},
                  {"termination", "optimality 0 <= 1e-08"}, {"initial_cost", 2.0}, {"final_cost", 1.0}}},
      {"gain_sets", {{{"name", "gains"},
                      {"parameters", {{{"name", "kp"}, {"initial", 1.0}, {"final", 2.5}, {"lower", 0.0}, {"upper", 2.5},
                                       {"at_bound", true}}}}}}},
      {"scenarios", {{{"name", "trip"},
                      {"before", {{"rmse_m/s", 0.2}, {"ise_(m/s)^2.s", 0.04}}},
                      {"after", {{"rmse_m/s", 0.1}, {"ise_(m/s)^2.s", 0.01}}}}}}};
  const std::string h = TuneHeadline(s);
  CHECK(h.find("converged after 3 iterations") != std::string::npos);
  CHECK(h.find("at bound") != std::string::npos);
  CHECK(h.find("2.5") != std::string::npos);
  const size_t ise = h.find("ISE [(m/s)^2.s]"), rmse = h.find("RMSE [m/s]");
  REQUIRE(ise != std::string::npos);
  REQUIRE(rmse != std::string::npos);
  CHECK(ise < rmse);  // (5.83) before (5.86), not alphabetical
  CHECK(h.find("0.01") != std::string::npos);
  CHECK(h.find("starts") == std::string::npos);  // one start: no multi-start line

  json multi = s;
  multi["solver"]["starts"] = json::array({json::object(), json::object(), json::object()});
  multi["solver"]["best_start"] = 2;
  multi["solver"]["all_starts_wall_time_s"] = 0.75;
  const std::string m = TuneHeadline(multi);
  CHECK(m.find("the best of 3 starts: start 2") != std::string::npos);
  CHECK(m.find("all starts 0.75 s") != std::string::npos);
}

TEST_CASE("the observers headline marks what did not run or diverged", "[app]") {
  const json s = {{"cases", {{{"order", 4},
                              {"methods", {{{"method", "thesis"}, {"run", true}, {"diverged_at_s", 3.5}},
                                           {{"method", "kalman"}, {"run", true}, {"diverged_at_s", nullptr},
                                            {"ise_bit_speed_rad2_per_s", 0.0014}, {"step_ns", 160.0}},
                                           {{"method", "joint_ekf"}, {"run", false}}}}}}}};
  const std::string h = ObserversHeadline(s);
  CHECK(h.find("diverged at 3.5 s") != std::string::npos);
  CHECK(h.find("not run") != std::string::npos);
  CHECK(h.find("0.0014") != std::string::npos);
}

TEST_CASE("a terminal table aligns columns by code point and numbers on the right", "[app]") {
  const std::string t = TerminalTable({"ω [rad/s]", "law"}, {{"1.5", "karnopp"}, {"12", "-"}});
  CHECK(t == "  ω [rad/s]  law\n        1.5  karnopp\n         12  -\n");
  CHECK(DisplayWidth("ω") == 1);
}

}  // namespace
}  // namespace derrick::app
