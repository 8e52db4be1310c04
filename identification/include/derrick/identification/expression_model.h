#pragma once

// A grey-box model written in a job file (greybox_model.h): states, inputs, parameters and outputs
// by name, each state's derivative and each output as an expression (expression.h), compiled once,
// evaluated on double and on the Jet.
//
//   ExpressionModelSpec s;                       // the cascaded tanks, Torricelli outflow
//   s.states = {{"h1", "V", ""}, {"h2", "V", ""}}; s.inputs = {{"u", "V", ""}};
//   s.parameters = {{"k1", "", ""}, {"k2", "", ""}, {"k3", "", ""}};
//   s.outputs = {{"y", "V", ""}};
//   s.derivatives = {"-k1*sqrt(h1) + k3*u", "k1*sqrt(h1) - k2*sqrt(h2)"};
//   s.output_expressions = {"h2"};
//   auto model = MakeExpressionModel(s);         // throws ExpressionModelError at the bad one

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "derrick/identification/expression.h"
#include "derrick/identification/greybox_model.h"

namespace derrick::identification {

struct ExpressionModelSpec {
  std::string name = "expression";
  std::vector<GreyBoxQuantity> states, inputs, parameters, outputs;
  /// Named intermediate expressions (name, text), in order: each may use the states, inputs,
  /// parameters and the definitions before it, and is evaluated once per right-hand side.
  std::vector<std::pair<std::string, std::string>> definitions;
  std::vector<std::string> derivatives;         ///< per state: d(state)/dt
  std::vector<std::string> output_expressions;  ///< per output
};

/// A parse error in one of the model's expressions: which one (a definition, a state's derivative
/// or an output), and where in it.
class ExpressionModelError : public ExpressionError {
 public:
  enum class Part { kDefinition, kDerivative, kOutput };
  ExpressionModelError(const ExpressionError& e, Part part, int index)
      : ExpressionError(e.what(), e.column()), part_(part), index_(index) {}
  Part part() const { return part_; }
  bool output() const { return part_ == Part::kOutput; }
  int index() const { return index_; }

 private:
  Part part_;
  int index_;
};

/// The names a model's expressions may use (its states, inputs, parameters and definitions), with
/// where each lives. Throws ExpressionError (column 0) for a name declared twice or a name that is a
/// function.
std::vector<std::pair<std::string, ExpressionSymbol>> ExpressionSymbols(const ExpressionModelSpec& spec);

/// Compiles every expression. Throws ExpressionModelError for the first that does not parse, and
/// std::invalid_argument when the counts do not match the states and outputs.
std::unique_ptr<GreyBoxModel> MakeExpressionModel(const ExpressionModelSpec& spec);

}  // namespace derrick::identification
