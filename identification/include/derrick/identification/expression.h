#pragma once

// Arithmetic expressions for models written in a job file: parsed once into a small stack program
// that evaluates on double and on the least-squares engine's Jet, so that a model a user writes in
// TOML is fitted with exact derivatives, as a C++ model is.
//
// Grammar (precedence from low to high; ^ is right-associative, the others left):
//   expression  := comparison
//   comparison  := sum [("<" | "<=" | ">" | ">=" | "==" | "!=") sum]     (1 or 0)
//   sum         := product {("+" | "-") product}
//   product     := unary {("*" | "/") unary}
//   unary       := ("-" | "+") unary | power
//   power       := primary ["^" unary]
//   primary     := number | name | name "(" expression {"," expression} ")" | "(" expression ")"
// Functions: sqrt exp log sin cos tanh abs sign (one argument), min max (two), if(c, a, b) (a where
// c ≠ 0, else b; the condition is decided on values, each branch carries its derivatives).
// Names are looked up in the symbol table the caller gives (a model's states, inputs, parameters,
// and its definitions: named intermediate expressions, evaluated once per right-hand side).

#include <cstdint>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

namespace derrick::identification {

/// Where a name lives when the program runs: which array, which index.
struct ExpressionSymbol {
  enum class Kind { kState, kInput, kParameter, kDefinition } kind;
  int index;
};

/// A parse error: `column` is 1-based within the expression text.
class ExpressionError : public std::runtime_error {
 public:
  ExpressionError(const std::string& what, int column) : std::runtime_error(what), column_(column) {}
  int column() const { return column_; }

 private:
  int column_;
};

class Expression {
 public:
  /// Parses `text` against the names in `symbols`. Throws ExpressionError at the offending column
  /// (an unknown name, a missing operand or parenthesis, a function with the wrong arity).
  static Expression Compile(const std::string& text,
                            const std::vector<std::pair<std::string, ExpressionSymbol>>& symbols);

  /// The value at (x, u, p), with `d` the values of the model's definitions (named intermediate
  /// expressions) an expression may use. Instantiated for double and solvers::TuningJet.
  template <typename T>
  T Evaluate(const T* x, const double* u, const T* p, const T* d = nullptr) const;

  const std::string& text() const { return text_; }

  // The program: postfix instructions.
  enum class Op : std::uint8_t {
    kConstant, kState, kInput, kParameter, kDefinition,
    kAdd, kSubtract, kMultiply, kDivide, kPower, kPowerConstant, kNegate,
    kLess, kLessEqual, kGreater, kGreaterEqual, kEqual, kNotEqual,
    kSqrt, kExp, kLog, kSin, kCos, kTanh, kAbs, kSign, kMin, kMax, kIf
  };
  struct Instruction {
    Op op;
    int index = 0;       ///< symbol index
    double value = 0.0;  ///< constant
  };

 private:
  std::string text_;
  std::vector<Instruction> program_;
  int max_stack_ = 0;
};

}  // namespace derrick::identification
