#pragma once
// Bulirsch's generalized complete elliptic integral
//
//   cel(kc, p, a, b) = integral_0^{pi/2} (a cos^2 t + b sin^2 t)
//                      / ((cos^2 t + p sin^2 t) sqrt(cos^2 t + kc^2 sin^2 t)) dt
//
// (R. Bulirsch, Numer. Math. 7, 78-90 (1965); 13, 305-315 (1969)). It contains K, E and Pi as special
// cases, e.g. K(k) = cel(kc, 1, 1, 1), E(k) = cel(kc, 1, 1, kc^2) with kc = sqrt(1 - k^2), and
// evaluates them with one quadratically convergent Landen/AGM-type iteration. It is linear in (a, b).
//
// p <= 0 (the Cauchy principal value for p < 0) goes through Bulirsch's transformation to a
// positive p; p = 0 exactly, which the cylinder field meets at rho = R (with b = gamma = 0 too),
// takes that same branch. The integral exists at p = 0 only for b = 0 (b sin^2/cos^2 diverges);
// then the integrand is regular and the branch gives it.
//
// The template runs on double and on the forward-mode jets of cylinder_jet.h (the iteration is
// smooth in all four arguments; the stopping test looks at values only). Never throws, never
// allocates. kc = 0 (the logarithmic singularity of K) returns +inf or nan.
#include <cmath>
#include <limits>

namespace capsim::magnetics {

namespace cel_internal {
inline double ValueOf(double x) { return x; }
// Stop when the arithmetic and geometric means agree to kTol; the error then is ~kTol^2, below
// double rounding (measured: tests/magnetics/cylinder_field_test.cc, CelMatchesQuadrature).
inline constexpr double kTol = 1e-8;
}  // namespace cel_internal

template <typename T>
T CelGeneric(const T& kc_in, const T& p_in, const T& a_in, const T& b_in) {
  using std::abs;
  using std::sqrt;
  using cel_internal::ValueOf;
  constexpr double kHalfPi = 1.57079632679489661923;
  // kc = 0: the logarithmic singularity of K (the iteration would never meet its stopping test).
  if (ValueOf(kc_in) == 0) return T(std::numeric_limits<double>::infinity());
  T qc = ValueOf(kc_in) < 0 ? T(-kc_in) : kc_in;
  T a = a_in;
  T b = b_in;
  T p = p_in;
  T e = qc;
  T em = T(1.0);
  if (ValueOf(p) > 0) {
    p = sqrt(p);
    b = b / p;
  } else {
    // Bulirsch's reduction of p <= 0 to the positive parameter f / g.
    T f = qc * qc;
    T q = T(1.0) - f;
    const T g = T(1.0) - p;
    f = f - p;
    q = q * (b - a * p);
    p = sqrt(f / g);
    a = (a - b) / g;
    b = a * p - q / (g * g * p);
  }
  // Quadratic convergence: at most ~7 passes even for kc ~ 1e-12 (next to an edge ring).
  for (int pass = 0; pass < 64; ++pass) {
    T f = a;
    a = a + b / p;
    T g = e / p;
    b = b + f * g;
    b = b + b;
    p = g + p;
    g = em;
    em = em + qc;
    if (abs(ValueOf(g) - ValueOf(qc)) <= ValueOf(g) * cel_internal::kTol) break;
    qc = sqrt(e);
    qc = qc + qc;
    e = qc * em;
  }
  return kHalfPi * (b + a * em) / (em * (em + p));
}

// The double-precision entry point.
double Cel(double kc, double p, double a, double b);

}  // namespace capsim::magnetics
