#include "derrick/identification/expression_model.h"

#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "derrick/identification/cascaded_tanks_model.h"
#include "derrick/identification/greybox_fit.h"

namespace derrick::identification {
namespace {

using Catch::Matchers::Contains;

GreyBoxRecord Steps() {
  GreyBoxRecord r;
  r.name = "steps";
  r.sample_time = 4.0;
  r.inputs.assign(1, std::vector<double>(400));
  for (int k = 0; k < 400; ++k) r.inputs[0][k] = (k / 50) % 2 ? 9.0 : 3.0;  // drives the upper tank to overflow
  r.outputs.assign(1, {});
  r.initial_state = {2.0, 3.0};
  return r;
}

// k1 k2 k3 k4 k5 hmax ymax offset: both tanks overflow on the steps of 9 V.
const std::vector<double> kParameters = {0.05, 0.045, 0.035, 0.05, 0.6, 6.0, 7.0, -0.5};

TEST_CASE("an expression model equals its C++ twin to 1e-12, overflow included") {
  const auto expr = MakeExpressionModel(CascadedTanksExpressions());
  const auto cpp = MakeCascadedTanksModel();
  const GreyBoxRecord r = Steps();
  const auto a = SimulateGreyBox(*expr, kParameters, r, r.initial_state, 4);
  const auto b = SimulateGreyBox(*cpp, kParameters, r, r.initial_state, 4);
  double worst = 0, top = 0, highest = 0;
  for (size_t k = 0; k < a[0].size(); ++k) {
    worst = std::max(worst, std::abs(a[0][k] - b[0][k]));
    top = std::max(top, std::abs(b[0][k]));
    highest = std::max(highest, b[0][k]);
  }
  CHECK(worst <= 1e-12 * top);
  // The run reaches the lower tank's overflow branch: the reading held at ymax (past it by the one
  // RK4 step of 1 s that crosses it).
  CHECK(highest >= kParameters[6]);
  CHECK(highest < kParameters[6] + 0.5);
}

TEST_CASE("an expression model's Jacobians equal its C++ twin's and central differences") {
  const auto expr = MakeExpressionModel(CascadedTanksExpressions());
  const auto cpp = MakeCascadedTanksModel();
  GreyBoxRecord r = Steps();
  r.inputs[0].assign(400, 2.0);  // levels settle at h1 = 4 < hmax, y = 6.1 < ymax: smooth, no overflow
  const auto se = GreyBoxSensitivities(*expr, kParameters, r, r.initial_state, 4);
  const auto sc = GreyBoxSensitivities(*cpp, kParameters, r, r.initial_state, 4);
  for (size_t i = 0; i < kParameters.size(); ++i) {
    double worst_twin = 0, worst_fd = 0, scale = 0;
    const double h = 1e-6 * std::abs(kParameters[i]);
    std::vector<double> up = kParameters, down = kParameters;
    up[i] += h;
    down[i] -= h;
    const auto yu = SimulateGreyBox(*expr, up, r, r.initial_state, 4);
    const auto yd = SimulateGreyBox(*expr, down, r, r.initial_state, 4);
    for (size_t k = 0; k < se[0].size(); ++k) {
      worst_twin = std::max(worst_twin, std::abs(se[0][k][i] - sc[0][k][i]));
      worst_fd = std::max(worst_fd, std::abs(se[0][k][i] - (yu[0][k] - yd[0][k]) / (2 * h)));
      scale = std::max(scale, std::abs(sc[0][k][i]));
    }
    INFO("parameter " << i);
    CHECK(worst_twin <= 1e-12 * std::max(scale, 1.0));
    CHECK(worst_fd <= 1e-5 * std::max(scale, 1e-3));
  }
}

TEST_CASE("expressions: precedence, functions and the conditional") {
  ExpressionModelSpec s;
  s.states = {{"x", "", ""}};
  s.parameters = {{"a", "", ""}};
  s.outputs = {{"y", "", ""}};
  s.derivatives = {"0"};
  const std::vector<std::pair<std::string, double>> cases = {
      {"1 + 2*3", 7.0},         {"-2^2", -4.0},          {"2^3^2", 512.0},      {"(1 + 2)*3", 9.0},
      {"8/4/2", 1.0},           {"a*x - 1", 5.0},        {"sqrt(16) + abs(-2)", 6.0},
      {"min(3, a) + max(x, 1)", 5.0},                    {"if(x > 1, 10, 20)", 10.0},
      {"if(x <= 1, 10, 20)", 20.0},                      {"sign(-3) + exp(0) + log(1)", 0.0},
      {"tanh(0) + sin(0) + cos(0)", 1.0},                {"x == 2", 1.0},       {"x != 2", 0.0},
      {"1.5e1 + .5", 15.5}};
  const auto symbols = ExpressionSymbols(s);
  for (const auto& [text, value] : cases) {
    const Expression e = Expression::Compile(text, symbols);
    const double x = 2.0, a = 3.0;
    INFO(text);
    CHECK(e.Evaluate(&x, nullptr, &a) == Approx(value).margin(1e-15));
  }
}

TEST_CASE("expression errors name the column") {
  ExpressionModelSpec s = CascadedTanksExpressions();
  const auto symbols = ExpressionSymbols(s);
  const std::vector<std::tuple<std::string, int, std::string>> cases = {
      {"k1*sqrt(h1", 11, "expected ')'"},
      {"k1 * h9", 6, "unknown name 'h9'"},
      {"k1 + ", 6, "expected a number"},
      {"foo(h1)", 1, "unknown function 'foo'"},
      {"max(h1)", 7, "max takes 2 arguments"},
      {"h1 $ 2", 4, "unexpected '$'"},
      {"h1 * 1e400", 6, "the number '1e400' is not finite"},
      {std::string(201, '(') + "h1" + std::string(201, ')'), 201, "nested more than 200 levels deep"},
      {std::string(201, '-') + "h1", 201, "nested more than 200 levels deep"}};
  // 20 000 levels (a 40-KB job line) overflowed the stack before the limit.
  CHECK_THROWS_AS(Expression::Compile(std::string(20000, '(') + "h1" + std::string(20000, ')'), symbols),
                  ExpressionError);
  CHECK_NOTHROW(Expression::Compile(std::string(199, '(') + "h1" + std::string(199, ')'), symbols));
  for (const auto& [text, column, message] : cases) {
    INFO(text);
    try {
      Expression::Compile(text, symbols);
      FAIL("no error");
    } catch (const ExpressionError& e) {
      CHECK(e.column() == column);
      CHECK_THAT(e.what(), Contains(message));
    }
  }
  s.derivatives[1] = "k2*sqrt(h1) - k3*";
  try {
    MakeExpressionModel(s);
    FAIL("no error");
  } catch (const ExpressionModelError& e) {
    CHECK_FALSE(e.output());
    CHECK(e.index() == 1);
  }
  s = CascadedTanksExpressions();
  s.parameters.push_back({"h1", "", ""});
  CHECK_THROWS_AS(ExpressionSymbols(s), ExpressionError);
}

TEST_CASE("expression definitions: in order, each may use the ones before it") {
  ExpressionModelSpec s;
  s.states = {{"x", "", ""}};
  s.parameters = {{"a", "", ""}};
  s.outputs = {{"y", "", ""}};
  s.definitions = {{"twice", "2*x"}, {"more", "twice + a"}};
  s.derivatives = {"-more"};
  s.output_expressions = {"twice*more"};
  const auto m = MakeExpressionModel(s);
  const double x = 3.0, a = 1.0;
  double xdot = 0, y = 0;
  m->Derivatives(&x, nullptr, &a, &xdot);
  m->Outputs(&x, nullptr, &a, &y);
  CHECK(xdot == -7.0);
  CHECK(y == 42.0);
  // A definition cannot use a later one.
  s.definitions = {{"more", "twice + a"}, {"twice", "2*x"}};
  try {
    MakeExpressionModel(s);
    FAIL("no error");
  } catch (const ExpressionModelError& e) {
    CHECK(e.part() == ExpressionModelError::Part::kDefinition);
    CHECK(e.index() == 0);
    CHECK_THAT(e.what(), Contains("unknown name 'twice'"));
  }
}

}  // namespace
}  // namespace derrick::identification
