// solvers/distributed.h without a launch (one process): the byte messages the ranks exchange, and
// ForEachItem, which runs every item here. The MPI side is tested by tests/cluster (mpirun).

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "derrick/input_error.h"
#include "derrick/solvers/distributed.h"
#include "derrick/solvers/least_squares.h"

namespace dist = derrick::solvers::distributed;
using derrick::solvers::SolverOutcome;
using derrick::solvers::SolverStatus;

TEST_CASE("distributed messages carry doubles, strings and outcomes exactly", "[distributed]") {
  dist::ByteWriter w;
  const std::vector<double> values = {0.1, -0.0, std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::infinity(), std::nextafter(1.0, 2.0)};
  w.Put(values);
  w.Put(std::numeric_limits<double>::quiet_NaN());
  w.Put(std::string("a\0b", 3));
  w.Put(true);
  SolverOutcome o;
  o.status = SolverStatus::kStalled;
  o.termination = "3 steps in a row below the tolerance";
  o.iterations = 12;
  o.final_cost = 1.1988e-4;
  o.optimality = 236.0;
  o.optimality_tolerance = 1e-8;
  dist::PutSolverOutcome(w, o);

  dist::ByteReader r(w.bytes());
  const std::vector<double> back = r.GetDoubles();
  REQUIRE(back.size() == values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    CHECK(std::signbit(back[i]) == std::signbit(values[i]));
    CHECK(back[i] == values[i]);
  }
  CHECK(std::isnan(r.Get<double>()));
  CHECK(r.GetString() == std::string("a\0b", 3));
  CHECK(r.Get<bool>());
  SolverOutcome b;
  dist::GetSolverOutcome(r, b);
  CHECK(b.status == SolverStatus::kStalled);
  CHECK(b.termination == o.termination);
  CHECK(b.iterations == 12);
  CHECK(b.final_cost == o.final_cost);
  CHECK(b.optimality == 236.0);
  CHECK(b.optimality_tolerance == 1e-8);
  CHECK(r.done());
  // Reading past the end is an error, not garbage.
  CHECK_THROWS_AS(r.Get<int>(), std::runtime_error);
  double three[3];
  dist::ByteReader again(w.bytes());
  CHECK_THROWS_AS(again.GetDoubles(three, 3), std::runtime_error);  // the message holds 5
}

TEST_CASE("a least-squares result travels whole, the polish's record included", "[distributed]") {
  derrick::solvers::LeastSquaresResult x;
  x.status = SolverStatus::kStalled;
  x.termination = "stalled; then BOBYQA";
  x.method = "bounded_lm";
  x.initial_cost = 1.35e-4;
  x.final_cost = 1.127e-4;
  x.successful_steps = 12;
  x.extrapolations = 2;
  x.polished = true;
  x.polish_initial_cost = 1.1988e-4;
  x.polish_evaluations = 33;
  x.wall_s = 2.5;
  x.parameters = {{-699.8, -100.99, 2825.3}};
  x.history = {{0, 1.35e-4, 0.1, true, 0.0059}, {13, 1.127e-4, 2.4, true, 0.70}};
  x.block_costs_final = {1.127e-4};
  const derrick::solvers::LeastSquaresResult y = dist::DeserializeResult(dist::SerializeResult(x));
  CHECK(y.status == x.status);
  CHECK(y.termination == x.termination);
  CHECK(y.final_cost == x.final_cost);
  CHECK(y.successful_steps == 12);
  CHECK(y.extrapolations == 2);
  CHECK(y.polished);
  CHECK(y.polish_initial_cost == x.polish_initial_cost);
  CHECK(y.polish_evaluations == 33);
  CHECK(y.parameters == x.parameters);
  REQUIRE(y.history.size() == 2);
  CHECK(y.history[1].iteration == 13);
  CHECK(y.block_costs_final == x.block_costs_final);
}

TEST_CASE("ForEachItem without a launch runs every item once, in item order, on any number of threads", "[distributed]") {
  REQUIRE_FALSE(dist::Active());
  for (int threads : {1, 2, 5}) {
    std::atomic<int> calls{0};
    // Recorded per item and checked here: Catch2's assertions are not thread-safe.
    std::vector<char> inside(7, 0);
    const std::vector<std::string> out = dist::ForEachItem(7, threads, [&](int i) {
      ++calls;
      inside[i] = dist::InsideItems();
      return std::to_string(i * i);
    });
    CHECK(calls == 7);
    for (int i = 0; i < 7; ++i) CHECK(inside[i] == 1);
    REQUIRE(out.size() == 7);
    for (int i = 0; i < 7; ++i) CHECK(out[i] == std::to_string(i * i));
    CHECK_FALSE(dist::InsideItems());
  }
  CHECK(dist::ForEachItem(0, 2, [](int) { return std::string("never"); }).empty());
}

TEST_CASE("ForEachItem rethrows an item's exception, InputError as itself", "[distributed]") {
  const auto failing = [](int i) -> std::string {
    if (i == 3) throw derrick::InputError("item 3 is bad");
    return "ok";
  };
  CHECK_THROWS_AS(dist::ForEachItem(6, 2, failing), derrick::InputError);
  CHECK_FALSE(dist::InsideItems());
  const std::vector<std::string> gathered = dist::GatherToRoot("mine");
  REQUIRE(gathered.size() == 1);
  CHECK(gathered[0] == "mine");
}
