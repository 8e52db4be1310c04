#pragma once

// A grey-box model: a physical state-space model ẋ = f(x, u, p), y = g(x, u, p) whose parameters p
// have names, units and meaning (an inertia, a stiffness, a friction level), as MATLAB's idnlgrey
// holds them. The fit (greybox_fit.h) simulates it on the measured inputs and adjusts the free
// parameters on simulation error, with exact derivatives: f and g are evaluated on double and on
// the least-squares engine's Jet through one templated definition.
//
// The inputs u are data (measured channels, or a boundary condition such as a measured top speed),
// so they stay double; states, parameters and outputs carry derivatives.
//
//   struct Tank {                                   // a C++ model: the signature and two templates
//     (optionally num_events() and template <T> Events(x, u, p, g): see GreyBoxModel::Events)
//     GreyBoxSignature signature() const;
//     template <typename T> void Derivatives(const T* x, const double* u, const T* p, T* xdot) const;
//     template <typename T> void Outputs(const T* x, const double* u, const T* p, T* y) const;
//   };
//   std::unique_ptr<GreyBoxModel> m = std::make_unique<GreyBoxModelOf<Tank>>(Tank{});

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "derrick/solvers/residual_model.h"

namespace derrick::identification {

/// The values a parameter can physically take: a mass, an inertia or a stiffness is > 0, a
/// damping or a friction level >= 0; an expression model's own parameters are unrestricted.
enum class PhysicalRange { kAny, kNonNegative, kPositive };

/// A named quantity of a model, with its SI unit and what it is.
struct GreyBoxQuantity {
  std::string name;
  std::string unit;
  std::string meaning;
  PhysicalRange range = PhysicalRange::kAny;  ///< parameters only: what a job may fix or bound it to
};

/// Whether `value` is in `range`; the expectation ("> 0", ">= 0") for a message otherwise.
inline bool InPhysicalRange(PhysicalRange range, double value) {
  return range == PhysicalRange::kAny || (range == PhysicalRange::kPositive ? value > 0.0 : value >= 0.0);
}
inline const char* PhysicalRangeText(PhysicalRange range) {
  return range == PhysicalRange::kPositive ? "> 0" : range == PhysicalRange::kNonNegative ? ">= 0" : "any value";
}

struct GreyBoxSignature {
  std::string name;  ///< the model's, e.g. "torsional_rig/stribeck"
  std::vector<GreyBoxQuantity> states, inputs, parameters, outputs;

  /// The index of `name` in `list`, or −1.
  static int IndexOf(const std::vector<GreyBoxQuantity>& list, const std::string& name);
};

class GreyBoxModel {
 public:
  using Jet = solvers::TuningJet;
  virtual ~GreyBoxModel() = default;
  virtual const GreyBoxSignature& signature() const = 0;
  virtual void Derivatives(const double* x, const double* u, const double* p, double* xdot) const = 0;
  virtual void Derivatives(const Jet* x, const double* u, const Jet* p, Jet* xdot) const = 0;
  virtual void Outputs(const double* x, const double* u, const double* p, double* y) const = 0;
  virtual void Outputs(const Jet* x, const double* u, const Jet* p, Jet* y) const = 0;

  /// Event functions of a model whose right-hand side switches (a stick band, an overflow): g_i(x,
  /// u, p), whose sign change marks a switch. The simulation ends its RK4 step on the switch, with
  /// the step length a Jet, so the switching time's dependence on the parameters enters the
  /// derivatives (the saltation of the sensitivities). None by default.
  virtual int num_events() const { return 0; }
  virtual void Events(const double*, const double*, const double*, double*) const {}
  virtual void Events(const Jet*, const double*, const Jet*, Jet*) const {}

  int num_states() const { return static_cast<int>(signature().states.size()); }
  int num_inputs() const { return static_cast<int>(signature().inputs.size()); }
  int num_parameters() const { return static_cast<int>(signature().parameters.size()); }
  int num_outputs() const { return static_cast<int>(signature().outputs.size()); }
};

/// Adapts a model written as two templates (see the file comment). Instantiating it instantiates
/// the model with the Jet: do it in one translation unit per model.
template <class Model>
class GreyBoxModelOf final : public GreyBoxModel {
 public:
  explicit GreyBoxModelOf(Model model) : model_(std::move(model)), signature_(model_.signature()) {}
  const GreyBoxSignature& signature() const override { return signature_; }
  void Derivatives(const double* x, const double* u, const double* p, double* xdot) const override {
    model_.Derivatives(x, u, p, xdot);
  }
  void Derivatives(const Jet* x, const double* u, const Jet* p, Jet* xdot) const override {
    model_.Derivatives(x, u, p, xdot);
  }
  void Outputs(const double* x, const double* u, const double* p, double* y) const override {
    model_.Outputs(x, u, p, y);
  }
  void Outputs(const Jet* x, const double* u, const Jet* p, Jet* y) const override { model_.Outputs(x, u, p, y); }
  int num_events() const override {
    if constexpr (requires(const Model& m) { m.num_events(); }) {
      return model_.num_events();
    } else {
      return 0;
    }
  }
  void Events(const double* x, const double* u, const double* p, double* g) const override { EventsOf(x, u, p, g); }
  void Events(const Jet* x, const double* u, const Jet* p, Jet* g) const override { EventsOf(x, u, p, g); }
  const Model& model() const { return model_; }

 private:
  template <typename T>
  void EventsOf(const T* x, const double* u, const T* p, T* g) const {
    if constexpr (requires(const Model& m) { m.Events(x, u, p, g); }) model_.Events(x, u, p, g);
  }

  Model model_;
  GreyBoxSignature signature_;
};

}  // namespace derrick::identification
