#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

namespace derrick {

template <typename T>
using VectorX = Eigen::Matrix<T, Eigen::Dynamic, 1>;

/// The double value of a scalar that is either double or a ceres::Jet. Used only for decisions
/// that are discrete by definition (friction phase, drum layer, saturation branch), never to drop
/// a derivative that the equations carry.
inline double ValueOf(double x) { return x; }
template <typename J>
  requires requires(const J& j) { j.a; }
double ValueOf(const J& x) {
  return x.a;
}

/// sign(x) as the thesis uses it in (3.55) and (3.57): -1, 0 or +1.
template <typename T>
T Sign(const T& x) {
  const double v = ValueOf(x);
  return T(v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0));
}

/// min/max/clamp that pick a branch by value, so they work for double and ceres::Jet alike.
template <typename T>
T Max(const T& a, const T& b) {
  return ValueOf(a) >= ValueOf(b) ? a : b;
}
template <typename T>
T Min(const T& a, const T& b) {
  return ValueOf(a) <= ValueOf(b) ? a : b;
}
template <typename T>
T Clamp(const T& x, const T& lo, const T& hi) {
  return Min(Max(x, lo), hi);
}
template <typename T>
T Abs(const T& x) {
  return ValueOf(x) < 0.0 ? T(-x) : x;
}

/// True when every component of the scalar (value and, for a Jet, every derivative) is finite.
inline bool IsFinite(double x) { return std::isfinite(x); }
template <typename J>
  requires requires(const J& j) { j.a; j.v; }
bool IsFinite(const J& x) {
  return std::isfinite(x.a) && x.v.allFinite();
}

}  // namespace derrick
