#pragma once

// A discrete single-input single-output state-space filter that runs one sample per call:
//
//   y[k]   = Cd x[k] + Dd u[k]
//   x[k+1] = Ad x[k] + Bd u[k]
//
//   // A continuous design, discretised by Tustin at h = 1 ms, then stepped:
//   DiscreteFilter<double> f(C2dTustin(Realize(k_of_s), 1e-3));
//   for (...) u = f.Update(error);
//
// It is templated on the scalar: with T = ceres::Jet the matrices carry the derivatives of whatever
// design produced them (C2dTustin and RealizeControllable are templated too), so a tuner can
// differentiate a simulated response with respect to controller parameters.
//
// Update() and Peek() do not allocate: the state and a scratch vector are sized at construction,
// and the products are plain loops (Eigen's dynamic-size products with custom scalars may make
// temporaries). Copying the filter allocates, as copying any Eigen dynamic matrix does.
//
// Misuse: the system must be discrete (sample_time > 0) and its matrices consistently sized;
// the constructor throws InputError otherwise.

#include <sstream>

#include <Eigen/Core>

#include "derrick/input_error.h"
#include "derrick/lti/state_space.h"
#include "derrick/scalar.h"

namespace derrick::lti {

template <typename T>
class DiscreteFilter final {
 public:
  /// A filter with no states and zero gain; assign a real one before use.
  DiscreteFilter() = default;

  explicit DiscreteFilter(const StateSpace<T>& sys) : sys_(sys) {
    const Eigen::Index n = sys_.a.rows();
    if (!sys_.is_discrete()) throw InputError("discrete filter: the system is continuous; discretise it first");
    if (sys_.a.cols() != n || sys_.b.size() != n || sys_.c.size() != n) {
      std::ostringstream msg;
      msg << "discrete filter: inconsistent sizes, A " << sys_.a.rows() << "x" << sys_.a.cols() << ", B "
          << sys_.b.size() << ", C " << sys_.c.size();
      throw InputError(msg.str());
    }
    x_ = VectorX<T>::Constant(n, T(0.0));
    next_ = x_;
  }

  /// One sample: returns y[k] for input u[k] and advances the state to x[k+1].
  T Update(const T& u) {
    const T y = Peek(u);
    Advance(u);
    return y;
  }

  /// y[k] for input u[k] without advancing the state (for anti-windup decisions before committing).
  T Peek(const T& u) const {
    T y = sys_.d * u;
    for (Eigen::Index j = 0; j < x_.size(); ++j) y += sys_.c(j) * x_(j);
    return y;
  }

  /// x[k] → x[k+1] = Ad x[k] + Bd u[k].
  void Advance(const T& u) {
    const Eigen::Index n = x_.size();
    for (Eigen::Index i = 0; i < n; ++i) {
      T s = sys_.b(i) * u;
      for (Eigen::Index j = 0; j < n; ++j) s += sys_.a(i, j) * x_(j);
      next_(i) = s;
    }
    x_.swap(next_);
  }

  /// Zero state.
  void Reset() { x_.setConstant(T(0.0)); }
  /// A given state, e.g. the steady state for a constant input (bumpless start). Throws
  /// InputError if its size is not num_states().
  void Reset(const VectorX<T>& x0) {
    if (x0.size() != x_.size()) throw InputError("discrete filter: reset state has the wrong size");
    x_ = x0;
  }

  const VectorX<T>& state() const { return x_; }
  const StateSpace<T>& system() const { return sys_; }
  int num_states() const { return static_cast<int>(x_.size()); }
  double sample_time() const { return sys_.sample_time; }

 private:
  StateSpace<T> sys_;
  VectorX<T> x_;
  VectorX<T> next_;  // scratch for Advance, so it neither allocates nor aliases x_
};

}  // namespace derrick::lti
