#include "derrick/io/state_segments.h"

#include <fstream>

#include <catch2/catch.hpp>

#include "apps/support/temp_dir.h"
#include "derrick/input_error.h"

namespace derrick::io {
namespace {

using Catch::Matchers::Contains;

TEST_CASE("rig-state runs: consecutive rows in the wanted states, long enough") {
  const std::vector<long> codes = {0, 8, 8, 8, 3, 8, 9, 9, 9, 9, 2, 8, 8};
  const auto runs = StateRuns(codes, {8, 9}, 3);
  REQUIRE(runs.size() == 2);
  CHECK(runs[0] == std::pair<std::size_t, std::size_t>{1, 3});
  CHECK(runs[1] == std::pair<std::size_t, std::size_t>{5, 9});  // 8 then 9s: one run of both states
  CHECK(StateRuns(codes, {8}, 2).size() == 2);                    // rows 1-3 and 11-12; row 5 alone is short
  CHECK(StateRuns(codes, {7}, 1).empty());
}

TEST_CASE("rig-state files: one integer per line, located errors") {
  derrick::app::testing::TempDir tmp;
  const auto good = tmp.path() / "states.txt";
  std::ofstream(good) << "0\n8\n\n9\n";
  CHECK(ReadStateCodes(good) == std::vector<long>{0, 8, 9});
  const auto bad = tmp.path() / "bad.txt";
  std::ofstream(bad) << "0\n8\ntripping\n";
  CHECK_THROWS_WITH(ReadStateCodes(bad), Contains("bad.txt:3") && Contains("'tripping'"));
  CHECK_THROWS_AS(ReadStateCodes(tmp.path() / "missing.txt"), InputError);
}

}  // namespace
}  // namespace derrick::io
