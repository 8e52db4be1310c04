// The Jet instantiation of the expression model lives here (greybox_model.h: one translation unit
// per model).

#include "derrick/identification/expression_model.h"

#include <stdexcept>

namespace derrick::identification {
namespace {

struct ExpressionModel {
  GreyBoxSignature sig;
  std::vector<Expression> definitions, derivatives, outputs;

  GreyBoxSignature signature() const { return sig; }

  // The definitions' values at (x, u, p), in a per-thread scratch (a Jet's construction is not free).
  template <typename T>
  const T* Definitions(const T* x, const double* u, const T* p) const {
    static thread_local std::vector<T> d;
    if (d.size() < definitions.size()) d.resize(definitions.size());
    for (size_t i = 0; i < definitions.size(); ++i) d[i] = definitions[i].Evaluate(x, u, p, d.data());
    return d.data();
  }
  template <typename T>
  void Derivatives(const T* x, const double* u, const T* p, T* xdot) const {
    const T* d = Definitions(x, u, p);
    for (size_t i = 0; i < derivatives.size(); ++i) xdot[i] = derivatives[i].Evaluate(x, u, p, d);
  }
  template <typename T>
  void Outputs(const T* x, const double* u, const T* p, T* y) const {
    const T* d = Definitions(x, u, p);
    for (size_t i = 0; i < outputs.size(); ++i) y[i] = outputs[i].Evaluate(x, u, p, d);
  }
};

constexpr const char* kReserved[] = {"sqrt", "exp", "log", "sin", "cos", "tanh", "abs", "sign", "min", "max", "if"};

}  // namespace

std::vector<std::pair<std::string, ExpressionSymbol>> ExpressionSymbols(const ExpressionModelSpec& spec) {
  std::vector<std::pair<std::string, ExpressionSymbol>> out;
  auto add = [&](const std::vector<GreyBoxQuantity>& list, ExpressionSymbol::Kind kind) {
    for (size_t i = 0; i < list.size(); ++i) {
      for (const auto& [n, s] : out) {
        if (n == list[i].name) throw ExpressionError("the name '" + n + "' is declared twice", 0);
      }
      for (const char* r : kReserved) {
        if (list[i].name == r) throw ExpressionError("'" + list[i].name + "' is a function, not a name", 0);
      }
      out.push_back({list[i].name, {kind, static_cast<int>(i)}});
    }
  };
  add(spec.states, ExpressionSymbol::Kind::kState);
  add(spec.inputs, ExpressionSymbol::Kind::kInput);
  add(spec.parameters, ExpressionSymbol::Kind::kParameter);
  std::vector<GreyBoxQuantity> definitions;
  for (const auto& [name, text] : spec.definitions) definitions.push_back({name, "", ""});
  add(definitions, ExpressionSymbol::Kind::kDefinition);
  return out;
}

std::unique_ptr<GreyBoxModel> MakeExpressionModel(const ExpressionModelSpec& spec) {
  if (spec.derivatives.size() != spec.states.size() || spec.output_expressions.size() != spec.outputs.size()) {
    throw std::invalid_argument("expression model: one derivative per state and one expression per output");
  }
  const auto symbols = ExpressionSymbols(spec);
  const size_t base = symbols.size() - spec.definitions.size();
  ExpressionModel m;
  m.sig.name = spec.name;
  m.sig.states = spec.states;
  m.sig.inputs = spec.inputs;
  m.sig.parameters = spec.parameters;
  m.sig.outputs = spec.outputs;
  using Part = ExpressionModelError::Part;
  for (size_t i = 0; i < spec.definitions.size(); ++i) {
    // A definition sees only the definitions before it.
    const std::vector<std::pair<std::string, ExpressionSymbol>> visible(symbols.begin(), symbols.begin() + base + i);
    try {
      m.definitions.push_back(Expression::Compile(spec.definitions[i].second, visible));
    } catch (const ExpressionError& e) {
      throw ExpressionModelError(e, Part::kDefinition, static_cast<int>(i));
    }
  }
  for (size_t i = 0; i < spec.derivatives.size(); ++i) {
    try {
      m.derivatives.push_back(Expression::Compile(spec.derivatives[i], symbols));
    } catch (const ExpressionError& e) {
      throw ExpressionModelError(e, Part::kDerivative, static_cast<int>(i));
    }
  }
  for (size_t i = 0; i < spec.output_expressions.size(); ++i) {
    try {
      m.outputs.push_back(Expression::Compile(spec.output_expressions[i], symbols));
    } catch (const ExpressionError& e) {
      throw ExpressionModelError(e, Part::kOutput, static_cast<int>(i));
    }
  }
  return std::make_unique<GreyBoxModelOf<ExpressionModel>>(std::move(m));
}

}  // namespace derrick::identification
