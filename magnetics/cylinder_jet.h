#pragma once
// Truncated two-variable Taylor jets for forward-mode differentiation of the cylinder kernel.
//
// Jet<1> carries a value and its gradient in two variables (u0, u1); Jet<2> adds the three second
// derivatives (h00 = d2/du0^2, h01 = d2/du0 du1, h11 = d2/du1^2). The rules are the product,
// quotient and square-root rules differentiated once more:
//   (u w)_ij = u_ij w + u_i w_j + u_j w_i + u w_ij
//   q = u / w:   q_i = (u_i - q w_i) / w,  q_ij = (u_ij - q_i w_j - q_j w_i - q w_ij) / w
//   s = sqrt(u): s_i = u_i / (2 s),       s_ij = (u_ij - 2 s_i s_j) / (2 s)
// Fixed size, no allocation; cheaper than nested Eigen::AutoDiffScalar because the Hessian part is
// symmetric and stored once. Private to the cylinder field implementation.
#include <cmath>

namespace capsim::magnetics::cylinder_internal {

template <int kOrder>
struct Jet {
  static_assert(kOrder == 1 || kOrder == 2, "first or second order");
  double v = 0;                   // value
  double d0 = 0, d1 = 0;          // first derivatives
  double h00 = 0, h01 = 0, h11 = 0;  // second derivatives (kOrder == 2 only)

  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: a constant lifts implicitly, as in Eigen's AutoDiff
  // The independent variable number `index` (0 or 1) at `value`.
  static Jet Variable(double value, int index) {
    Jet j(value);
    (index == 0 ? j.d0 : j.d1) = 1.0;
    return j;
  }
};

template <int N>
inline Jet<N> operator+(const Jet<N>& x, const Jet<N>& y) {
  Jet<N> r;
  r.v = x.v + y.v;
  r.d0 = x.d0 + y.d0;
  r.d1 = x.d1 + y.d1;
  if constexpr (N == 2) {
    r.h00 = x.h00 + y.h00;
    r.h01 = x.h01 + y.h01;
    r.h11 = x.h11 + y.h11;
  }
  return r;
}

template <int N>
inline Jet<N> operator-(const Jet<N>& x) {
  Jet<N> r;
  r.v = -x.v;
  r.d0 = -x.d0;
  r.d1 = -x.d1;
  if constexpr (N == 2) {
    r.h00 = -x.h00;
    r.h01 = -x.h01;
    r.h11 = -x.h11;
  }
  return r;
}

template <int N>
inline Jet<N> operator-(const Jet<N>& x, const Jet<N>& y) {
  Jet<N> r;
  r.v = x.v - y.v;
  r.d0 = x.d0 - y.d0;
  r.d1 = x.d1 - y.d1;
  if constexpr (N == 2) {
    r.h00 = x.h00 - y.h00;
    r.h01 = x.h01 - y.h01;
    r.h11 = x.h11 - y.h11;
  }
  return r;
}

template <int N>
inline Jet<N> operator*(const Jet<N>& x, const Jet<N>& y) {
  Jet<N> r;
  r.v = x.v * y.v;
  r.d0 = x.d0 * y.v + x.v * y.d0;
  r.d1 = x.d1 * y.v + x.v * y.d1;
  if constexpr (N == 2) {
    r.h00 = x.h00 * y.v + 2.0 * x.d0 * y.d0 + x.v * y.h00;
    r.h01 = x.h01 * y.v + x.d0 * y.d1 + x.d1 * y.d0 + x.v * y.h01;
    r.h11 = x.h11 * y.v + 2.0 * x.d1 * y.d1 + x.v * y.h11;
  }
  return r;
}

template <int N>
inline Jet<N> operator*(double s, const Jet<N>& x) {
  Jet<N> r;
  r.v = s * x.v;
  r.d0 = s * x.d0;
  r.d1 = s * x.d1;
  if constexpr (N == 2) {
    r.h00 = s * x.h00;
    r.h01 = s * x.h01;
    r.h11 = s * x.h11;
  }
  return r;
}

template <int N>
inline Jet<N> operator*(const Jet<N>& x, double s) {
  return s * x;
}

template <int N>
inline Jet<N> operator/(const Jet<N>& x, const Jet<N>& y) {
  Jet<N> q;
  const double inv = 1.0 / y.v;
  q.v = x.v * inv;
  q.d0 = (x.d0 - q.v * y.d0) * inv;
  q.d1 = (x.d1 - q.v * y.d1) * inv;
  if constexpr (N == 2) {
    q.h00 = (x.h00 - 2.0 * q.d0 * y.d0 - q.v * y.h00) * inv;
    q.h01 = (x.h01 - q.d0 * y.d1 - q.d1 * y.d0 - q.v * y.h01) * inv;
    q.h11 = (x.h11 - 2.0 * q.d1 * y.d1 - q.v * y.h11) * inv;
  }
  return q;
}

template <int N>
inline Jet<N> operator/(const Jet<N>& x, double s) {
  return (1.0 / s) * x;
}

template <int N>
inline Jet<N> operator/(double s, const Jet<N>& y) {
  return Jet<N>(s) / y;
}

template <int N>
inline Jet<N> sqrt(const Jet<N>& x) {
  Jet<N> s;
  s.v = std::sqrt(x.v);
  const double inv2s = 0.5 / s.v;
  s.d0 = x.d0 * inv2s;
  s.d1 = x.d1 * inv2s;
  if constexpr (N == 2) {
    s.h00 = (x.h00 - 2.0 * s.d0 * s.d0) * inv2s;
    s.h01 = (x.h01 - 2.0 * s.d0 * s.d1) * inv2s;
    s.h11 = (x.h11 - 2.0 * s.d1 * s.d1) * inv2s;
  }
  return s;
}

template <int N>
inline double ValueOf(const Jet<N>& x) {
  return x.v;
}

}  // namespace capsim::magnetics::cylinder_internal
