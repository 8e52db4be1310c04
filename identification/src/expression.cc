// The Jet instantiation of expression evaluation lives here, with the parser.

#include "derrick/identification/expression.h"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "derrick/scalar.h"
#include "derrick/solvers/residual_model.h"

namespace derrick::identification {
namespace {

using Op = Expression::Op;
using Instruction = Expression::Instruction;

struct Function {
  const char* name;
  Op op;
  int arity;
};
constexpr Function kFunctions[] = {{"sqrt", Op::kSqrt, 1}, {"exp", Op::kExp, 1},   {"log", Op::kLog, 1},
                                   {"sin", Op::kSin, 1},   {"cos", Op::kCos, 1},   {"tanh", Op::kTanh, 1},
                                   {"abs", Op::kAbs, 1},   {"sign", Op::kSign, 1}, {"min", Op::kMin, 2},
                                   {"max", Op::kMax, 2},   {"if", Op::kIf, 3}};

// Recursive descent over the grammar of expression.h, emitting postfix code.
class Parser {
 public:
  Parser(const std::string& text, const std::vector<std::pair<std::string, ExpressionSymbol>>& symbols)
      : s_(text), symbols_(symbols) {}

  std::vector<Instruction> Run() {
    Comparison();
    Skip();
    if (i_ < s_.size()) Fail("unexpected '" + std::string(1, s_[i_]) + "'");
    return std::move(code_);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw ExpressionError(what, static_cast<int>(i_) + 1); }
  void Skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool Eat(const char* token) {
    Skip();
    const size_t n = std::char_traits<char>::length(token);
    if (s_.compare(i_, n, token) != 0) return false;
    i_ += n;
    return true;
  }
  void Emit(Op op, int index = 0, double value = 0.0) { code_.push_back({op, index, value}); }

  // Parentheses, function arguments, signs and exponents nest by recursion, each level through
  // Unary(): a limit there keeps an expression of 20 000 '(' (40 KB, within the job-file limit)
  // from overflowing the stack.
  static constexpr int kMaxNesting = 200;
  struct Nested {
    explicit Nested(Parser& p) : p(p) {
      if (++p.depth_ > kMaxNesting) p.Fail("nested more than " + std::to_string(kMaxNesting) + " levels deep");
    }
    ~Nested() { --p.depth_; }
    Parser& p;
  };

  void Comparison() {
    Sum();
    static const std::pair<const char*, Op> kOps[] = {{"<=", Op::kLessEqual}, {">=", Op::kGreaterEqual},
                                                      {"==", Op::kEqual},     {"!=", Op::kNotEqual},
                                                      {"<", Op::kLess},       {">", Op::kGreater}};
    for (const auto& [token, op] : kOps) {
      if (Eat(token)) {
        Sum();
        Emit(op);
        return;
      }
    }
  }
  void Sum() {
    Product();
    for (;;) {
      if (Eat("+")) {
        Product();
        Emit(Op::kAdd);
      } else if (Eat("-")) {
        Product();
        Emit(Op::kSubtract);
      } else {
        return;
      }
    }
  }
  void Product() {
    Unary();
    for (;;) {
      if (Eat("*")) {
        Unary();
        Emit(Op::kMultiply);
      } else if (Eat("/")) {
        Unary();
        Emit(Op::kDivide);
      } else {
        return;
      }
    }
  }
  void Unary() {
    const Nested nested(*this);
    if (Eat("-")) {
      Unary();
      Emit(Op::kNegate);
    } else if (Eat("+")) {
      Unary();
    } else {
      Power();
    }
  }
  void Power() {
    Primary();
    if (Eat("^")) {
      const size_t before = code_.size();
      Unary();  // right-associative: a^b^c = a^(b^c); a^-b allowed
      if (code_.size() == before + 1 && code_.back().op == Op::kConstant) {
        // A constant exponent: no log(base) in the derivative (a negative base stays defined).
        const double v = code_.back().value;
        code_.pop_back();
        Emit(Op::kPowerConstant, 0, v);
      } else {
        Emit(Op::kPower);
      }
    }
  }
  void Primary() {
    Skip();
    if (i_ >= s_.size()) Fail("expected a number, a name or '('");
    const char c = s_[i_];
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = s_.c_str() + i_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin) Fail("malformed number");
      if (!std::isfinite(v)) Fail("the number '" + s_.substr(i_, std::min<size_t>(40, end - begin)) + "' is not finite");
      i_ += static_cast<size_t>(end - begin);
      Emit(Op::kConstant, 0, v);
      return;
    }
    if (Eat("(")) {
      Comparison();
      if (!Eat(")")) Fail("expected ')'");
      return;
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const size_t start = i_;
      while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_')) ++i_;
      const std::string name = s_.substr(start, i_ - start);
      Skip();
      if (i_ < s_.size() && s_[i_] == '(') {
        ++i_;
        for (const Function& f : kFunctions) {
          if (name != f.name) continue;
          for (int a = 0; a < f.arity; ++a) {
            if (a > 0 && !Eat(",")) Fail(std::string(f.name) + " takes " + std::to_string(f.arity) + " arguments");
            Comparison();
          }
          if (!Eat(")")) Fail("expected ')' after the " + std::to_string(f.arity) + " argument(s) of " + f.name);
          Emit(f.op);
          return;
        }
        i_ = start;
        Fail("unknown function '" + name + "' (sqrt, exp, log, sin, cos, tanh, abs, sign, min, max, if)");
      }
      for (const auto& [n, symbol] : symbols_) {
        if (n != name) continue;
        Emit(symbol.kind == ExpressionSymbol::Kind::kState       ? Op::kState
             : symbol.kind == ExpressionSymbol::Kind::kInput     ? Op::kInput
             : symbol.kind == ExpressionSymbol::Kind::kParameter ? Op::kParameter
                                                                 : Op::kDefinition,
             symbol.index);
        return;
      }
      i_ = start;
      Fail("unknown name '" + name + "' (not a state, input, parameter or earlier definition of the model)");
    }
    Fail("unexpected '" + std::string(1, c) + "'");
  }

  const std::string& s_;
  const std::vector<std::pair<std::string, ExpressionSymbol>>& symbols_;
  size_t i_ = 0;
  int depth_ = 0;
  std::vector<Instruction> code_;
};

int StackDepth(const std::vector<Instruction>& code) {
  int depth = 0, most = 0;
  for (const Instruction& in : code) {
    switch (in.op) {
      case Op::kConstant: case Op::kState: case Op::kInput: case Op::kParameter: case Op::kDefinition: ++depth; break;
      case Op::kNegate: case Op::kSqrt: case Op::kExp: case Op::kLog: case Op::kSin: case Op::kCos:
      case Op::kTanh: case Op::kAbs: case Op::kSign: case Op::kPowerConstant: break;
      case Op::kIf: depth -= 2; break;
      default: --depth; break;  // binary
    }
    most = std::max(most, depth);
  }
  return most;
}

}  // namespace

Expression Expression::Compile(const std::string& text,
                               const std::vector<std::pair<std::string, ExpressionSymbol>>& symbols) {
  Expression e;
  e.text_ = text;
  e.program_ = Parser(text, symbols).Run();
  e.max_stack_ = StackDepth(e.program_);
  return e;
}

template <typename T>
T Expression::Evaluate(const T* x, const double* u, const T* p, const T* d) const {
  using std::cos;
  using std::exp;
  using std::log;
  using std::pow;
  using std::sin;
  using std::sqrt;
  using std::tanh;
  // The operand stack, one per thread and scalar, sized once: constructing it per call (a Jet
  // zeroes its derivatives) would cost more than the expression.
  static thread_local std::vector<T> stack;
  if (static_cast<int>(stack.size()) < max_stack_) stack.resize(max_stack_);
  T* st = stack.data();
  int top = 0;
  for (const Instruction& in : program_) {
    switch (in.op) {
      case Op::kConstant: st[top++] = T(in.value); break;
      case Op::kState: st[top++] = x[in.index]; break;
      case Op::kInput: st[top++] = T(u[in.index]); break;
      case Op::kParameter: st[top++] = p[in.index]; break;
      case Op::kDefinition: st[top++] = d[in.index]; break;
      case Op::kNegate: st[top - 1] = -st[top - 1]; break;
      case Op::kPowerConstant:
        st[top - 1] = in.value == 2.0 ? st[top - 1] * st[top - 1] : pow(st[top - 1], in.value);
        break;
      case Op::kSqrt: st[top - 1] = sqrt(st[top - 1]); break;
      case Op::kExp: st[top - 1] = exp(st[top - 1]); break;
      case Op::kLog: st[top - 1] = log(st[top - 1]); break;
      case Op::kSin: st[top - 1] = sin(st[top - 1]); break;
      case Op::kCos: st[top - 1] = cos(st[top - 1]); break;
      case Op::kTanh: st[top - 1] = tanh(st[top - 1]); break;
      case Op::kAbs: st[top - 1] = Abs(st[top - 1]); break;
      case Op::kSign: st[top - 1] = T(ValueOf(st[top - 1]) > 0 ? 1.0 : ValueOf(st[top - 1]) < 0 ? -1.0 : 0.0); break;
      case Op::kIf: {
        const T& b = st[top - 1];
        const T& a = st[top - 2];
        const bool c = ValueOf(st[top - 3]) != 0.0;
        st[top - 3] = c ? a : b;
        top -= 2;
        break;
      }
      default: {
        const T b = st[--top];
        T& a = st[top - 1];
        switch (in.op) {
          case Op::kAdd: a = a + b; break;
          case Op::kSubtract: a = a - b; break;
          case Op::kMultiply: a = a * b; break;
          case Op::kDivide: a = a / b; break;
          case Op::kPower: a = pow(a, b); break;
          case Op::kMin: a = ValueOf(b) < ValueOf(a) ? b : a; break;
          case Op::kMax: a = ValueOf(b) > ValueOf(a) ? b : a; break;
          case Op::kLess: a = T(ValueOf(a) < ValueOf(b) ? 1.0 : 0.0); break;
          case Op::kLessEqual: a = T(ValueOf(a) <= ValueOf(b) ? 1.0 : 0.0); break;
          case Op::kGreater: a = T(ValueOf(a) > ValueOf(b) ? 1.0 : 0.0); break;
          case Op::kGreaterEqual: a = T(ValueOf(a) >= ValueOf(b) ? 1.0 : 0.0); break;
          case Op::kEqual: a = T(ValueOf(a) == ValueOf(b) ? 1.0 : 0.0); break;
          case Op::kNotEqual: a = T(ValueOf(a) != ValueOf(b) ? 1.0 : 0.0); break;
          default: break;
        }
      }
    }
  }
  return st[0];
}

template double Expression::Evaluate<double>(const double*, const double*, const double*, const double*) const;
template solvers::TuningJet Expression::Evaluate<solvers::TuningJet>(const solvers::TuningJet*, const double*,
                                                                     const solvers::TuningJet*,
                                                                     const solvers::TuningJet*) const;

}  // namespace derrick::identification
