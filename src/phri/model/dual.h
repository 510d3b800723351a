// A forward-mode dual number with N directional derivatives, so that the model's equations are
// written once, on a scalar template, and their Jacobians follow from that one definition
// (phri::core does not depend on Ceres, whose Jet would do the same). Only what the model needs:
// + − × ÷ with dual and plain operands, cos and sin.
//
// Each rule is the textbook one, in an order chosen so that a Jacobian entry is rounded as the
// hand-written derivative would be: a plain factor scales the derivatives (no 0 · x terms), and
// x / y has derivative (x' − (x / y) y') / y.
#pragma once

#include <array>
#include <cmath>

namespace phri {

template <int N>
struct Dual {
  double v = 0.0;                // value
  std::array<double, N> d = {};  // derivatives along the N seeded directions

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT(google-explicit-constructor): a constant
  /// The independent variable number `index` (0 ≤ index < N) with value `value`.
  static Dual Variable(double value, int index) {
    Dual x(value);
    x.d[index] = 1.0;
    return x;
  }
};

template <int N>
Dual<N> operator-(const Dual<N>& x) {
  Dual<N> r(-x.v);
  for (int i = 0; i < N; ++i) r.d[i] = -x.d[i];
  return r;
}

template <int N>
Dual<N> operator+(const Dual<N>& x, const Dual<N>& y) {
  Dual<N> r(x.v + y.v);
  for (int i = 0; i < N; ++i) r.d[i] = x.d[i] + y.d[i];
  return r;
}
template <int N>
Dual<N> operator+(const Dual<N>& x, double y) {
  Dual<N> r = x;
  r.v += y;
  return r;
}
template <int N>
Dual<N> operator+(double x, const Dual<N>& y) {
  return y + x;
}

template <int N>
Dual<N> operator-(const Dual<N>& x, const Dual<N>& y) {
  Dual<N> r(x.v - y.v);
  for (int i = 0; i < N; ++i) r.d[i] = x.d[i] - y.d[i];
  return r;
}
template <int N>
Dual<N> operator-(const Dual<N>& x, double y) {
  Dual<N> r = x;
  r.v -= y;
  return r;
}
template <int N>
Dual<N> operator-(double x, const Dual<N>& y) {
  Dual<N> r = -y;
  r.v = x - y.v;
  return r;
}

template <int N>
Dual<N> operator*(const Dual<N>& x, const Dual<N>& y) {
  Dual<N> r(x.v * y.v);
  for (int i = 0; i < N; ++i) r.d[i] = x.v * y.d[i] + x.d[i] * y.v;
  return r;
}
template <int N>
Dual<N> operator*(const Dual<N>& x, double y) {
  Dual<N> r(x.v * y);
  for (int i = 0; i < N; ++i) r.d[i] = x.d[i] * y;
  return r;
}
template <int N>
Dual<N> operator*(double x, const Dual<N>& y) {
  Dual<N> r(x * y.v);
  for (int i = 0; i < N; ++i) r.d[i] = x * y.d[i];
  return r;
}

template <int N>
Dual<N> operator/(const Dual<N>& x, const Dual<N>& y) {
  Dual<N> r(x.v / y.v);
  for (int i = 0; i < N; ++i) r.d[i] = (x.d[i] - r.v * y.d[i]) / y.v;
  return r;
}
template <int N>
Dual<N> operator/(const Dual<N>& x, double y) {
  Dual<N> r(x.v / y);
  for (int i = 0; i < N; ++i) r.d[i] = x.d[i] / y;
  return r;
}

template <int N>
Dual<N> cos(const Dual<N>& x) {
  Dual<N> r(std::cos(x.v));
  const double slope = -std::sin(x.v);
  for (int i = 0; i < N; ++i) r.d[i] = slope * x.d[i];
  return r;
}
template <int N>
Dual<N> sin(const Dual<N>& x) {
  Dual<N> r(std::sin(x.v));
  const double slope = std::cos(x.v);
  for (int i = 0; i < N; ++i) r.d[i] = slope * x.d[i];
  return r;
}

}  // namespace phri
