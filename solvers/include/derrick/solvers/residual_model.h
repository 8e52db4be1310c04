#pragma once

#include <cmath>
#include <utility>

#include <ceres/jet.h>

#include "derrick/input_error.h"
#include "derrick/scalar.h"

namespace derrick::solvers {

/// The forward-mode derivative type of the tuners: 4 directional derivatives per pass, Ceres's
/// default stride of DynamicAutoDiffCostFunction. A parameter vector of n entries takes ⌈n/4⌉
/// passes through the simulation, which run on separate threads (see JetCostFunction).
using TuningJet = ceres::Jet<double, 4>;

/// A simulation viewed as a residual evaluator: parameters p (n values) → residuals r (m values),
/// for double and for TuningJet, through the same templated code (DESIGN.md §3). For tuning, a
/// closed-loop simulation writes r_k = √(w·dt)·e_k so that Σr² is the ISE (5.66)–(5.67).
///
/// Contract for implementations:
/// - Evaluate is const and reentrant: several threads call it at once on one object, so all
///   simulation state is local to the call;
/// - it returns false when the simulation diverges or a parameter set cannot be simulated (the
///   optimiser then rejects the step), and never writes NaN into a residual it reports as valid.
class ResidualModel {
 public:
  virtual ~ResidualModel() = default;
  virtual int num_parameters() const = 0;
  virtual int num_residuals() const = 0;
  virtual bool Evaluate(const double* parameters, double* residuals) const = 0;
  virtual bool Evaluate(const TuningJet* parameters, TuningJet* residuals) const = 0;
};

/// Adapts a functor with `template <typename T> bool operator()(const T* p, T* r) const` to a
/// ResidualModel. A DivergenceError or an InputError from the functor (a diverged simulation, a
/// parameter set the controller rejects) and any non-finite residual become `false`. Instantiating this
/// instantiates the functor with TuningJet: do it in one translation unit per functor.
template <class Functor>
class ResidualModelOf final : public ResidualModel {
 public:
  ResidualModelOf(Functor functor, int num_parameters, int num_residuals)
      : functor_(std::move(functor)), num_parameters_(num_parameters), num_residuals_(num_residuals) {}

  int num_parameters() const override { return num_parameters_; }
  int num_residuals() const override { return num_residuals_; }
  bool Evaluate(const double* p, double* r) const override { return Run(p, r); }
  bool Evaluate(const TuningJet* p, TuningJet* r) const override { return Run(p, r); }
  const Functor& functor() const { return functor_; }

 private:
  template <typename T>
  bool Run(const T* p, T* r) const {
    try {
      if (!functor_(p, r)) return false;
    } catch (const DivergenceError&) {
      return false;
    } catch (const InputError&) {
      return false;
    }
    for (int i = 0; i < num_residuals_; ++i) {
      if (!derrick::IsFinite(r[i])) return false;  // qualified: ADL would pick ceres::IsFinite
    }
    return true;
  }

  Functor functor_;
  int num_parameters_;
  int num_residuals_;
};

}  // namespace derrick::solvers
