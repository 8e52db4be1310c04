#pragma once

// Forward-mode automatic differentiation to second order: a value, its gradient and its Hessian
// with respect to N seeded inputs, propagated through +, −, ×, ÷, exp, log and pow by the chain rule
//   f(u): a = f(a_u),  g = f'·g_u,  H = f'·H_u + f''·g_u·g_uᵀ.
// ceres::Jet nested in itself would do the same, but its operators take only its own scalar, not
// double, so generic model code (x * 2.0) does not compile for Jet<Jet>; this type mixes with double.
// Used by the drilling optimiser for exact Hessians for Ipopt; cost O(N²) per operation.

#include <cmath>

#include <Eigen/Core>

namespace derrick::solvers {

template <int N>
struct SecondOrderJet {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  double a = 0.0;
  Vec g = Vec::Zero();
  Mat h = Mat::Zero();

  SecondOrderJet() = default;
  explicit SecondOrderJet(double value) : a(value) {}
  /// The k-th independent variable at `value`.
  static SecondOrderJet Variable(double value, int k) {
    SecondOrderJet j(value);
    j.g(k) = 1.0;
    return j;
  }
  SecondOrderJet& operator+=(const SecondOrderJet& o) { return *this = *this + o; }
  SecondOrderJet& operator-=(const SecondOrderJet& o) { return *this = *this - o; }
  SecondOrderJet& operator*=(const SecondOrderJet& o) { return *this = *this * o; }
  SecondOrderJet& operator/=(const SecondOrderJet& o) { return *this = *this / o; }
};

// f(u) with f(a), f'(a), f''(a) given.
template <int N>
SecondOrderJet<N> Chain(const SecondOrderJet<N>& u, double f, double df, double d2f) {
  SecondOrderJet<N> r(f);
  r.g = df * u.g;
  r.h = df * u.h + d2f * u.g * u.g.transpose();
  return r;
}

template <int N>
SecondOrderJet<N> operator+(SecondOrderJet<N> u, const SecondOrderJet<N>& v) {
  u.a += v.a, u.g += v.g, u.h += v.h;
  return u;
}
template <int N>
SecondOrderJet<N> operator-(SecondOrderJet<N> u, const SecondOrderJet<N>& v) {
  u.a -= v.a, u.g -= v.g, u.h -= v.h;
  return u;
}
template <int N>
SecondOrderJet<N> operator-(SecondOrderJet<N> u) {
  u.a = -u.a, u.g = -u.g, u.h = -u.h;
  return u;
}
template <int N>
SecondOrderJet<N> operator*(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  SecondOrderJet<N> r(u.a * v.a);
  r.g = u.a * v.g + v.a * u.g;
  r.h = u.a * v.h + v.a * u.h + u.g * v.g.transpose() + v.g * u.g.transpose();
  return r;
}
template <int N>
SecondOrderJet<N> Reciprocal(const SecondOrderJet<N>& v) {
  const double i = 1.0 / v.a;
  return Chain(v, i, -i * i, 2.0 * i * i * i);
}
template <int N>
SecondOrderJet<N> operator/(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  return u * Reciprocal(v);
}

// Mixed with double.
template <int N>
SecondOrderJet<N> operator+(SecondOrderJet<N> u, double s) {
  u.a += s;
  return u;
}
template <int N>
SecondOrderJet<N> operator+(double s, SecondOrderJet<N> u) {
  return u + s;
}
template <int N>
SecondOrderJet<N> operator-(SecondOrderJet<N> u, double s) {
  u.a -= s;
  return u;
}
template <int N>
SecondOrderJet<N> operator-(double s, const SecondOrderJet<N>& u) {
  return -u + s;
}
template <int N>
SecondOrderJet<N> operator*(SecondOrderJet<N> u, double s) {
  u.a *= s, u.g *= s, u.h *= s;
  return u;
}
template <int N>
SecondOrderJet<N> operator*(double s, const SecondOrderJet<N>& u) {
  return u * s;
}
template <int N>
SecondOrderJet<N> operator/(const SecondOrderJet<N>& u, double s) {
  return u * (1.0 / s);
}
template <int N>
SecondOrderJet<N> operator/(double s, const SecondOrderJet<N>& v) {
  return Reciprocal(v) * s;
}

template <int N>
SecondOrderJet<N> exp(const SecondOrderJet<N>& u) {
  const double e = std::exp(u.a);
  return Chain(u, e, e, e);
}
template <int N>
SecondOrderJet<N> log(const SecondOrderJet<N>& u) {
  return Chain(u, std::log(u.a), 1.0 / u.a, -1.0 / (u.a * u.a));
}
template <int N>
SecondOrderJet<N> pow(const SecondOrderJet<N>& u, double p) {
  return Chain(u, std::pow(u.a, p), p * std::pow(u.a, p - 1.0), p * (p - 1.0) * std::pow(u.a, p - 2.0));
}

// Comparisons look at the value, as ceres::Jet's do.
template <int N>
bool operator<(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  return u.a < v.a;
}
template <int N>
bool operator>(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  return u.a > v.a;
}
template <int N>
bool operator<=(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  return u.a <= v.a;
}
template <int N>
bool operator>=(const SecondOrderJet<N>& u, const SecondOrderJet<N>& v) {
  return u.a >= v.a;
}

}  // namespace derrick::solvers
