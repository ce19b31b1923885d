#pragma once
// Independent reference for the cylinder field tests: eq. (2) of the paper (Biot-Savart over the
// side-wall surface current K = M x n = M e_phi', M = Br / mu0) integrated numerically in long
// double, sharing no code with magnetics/.
//
// Source point (a cos phi', a sin phi', z'), field point (rho, 0, z) (axisymmetry). With
// d = r - r', q^2 = |d_xy|^2 = rho^2 + a^2 - 2 a rho cos phi', zeta = z - z':
//   e_phi' x d = (cos phi' zeta, sin phi' zeta, a - rho cos phi'),
//   B = (Br a / 4 pi) int_0^2pi dphi' int_-b^b dz' (e_phi' x d) / (q^2 + zeta^2)^(3/2).
// The z' integral is elementary (antiderivatives -1/sqrt(q^2+zeta^2) and
// zeta / (q^2 sqrt(q^2+zeta^2))), which leaves one smooth integral over phi' (the integrand is
// even in phi', so 2 x [0, pi]):
//   B_rho = (Br a / 2 pi) int_0^pi cos phi' [1/S- - 1/S+] dphi',  S± = sqrt(q^2 + (z ± b)^2),
//   B_z   = (Br a / 2 pi) int_0^pi (a - rho cos phi') / q^2 [(z+b)/S+ - (z-b)/S-] dphi'.
// Written cancellation-free (1/S- - 1/S+ = 4 z b / (S- S+ (S- + S+)), q^2 and a - rho cos phi'
// through 1 - cos phi' = 2 sin^2(phi'/2)) and integrated by adaptive Gauss-Kronrod (7, 15).
// ReferenceFieldDoubleQuadrature integrates both z' and phi' numerically (nested adaptive G-K) and
// checks the elementary z' step. Test-only code: it allocates freely.
#include <cmath>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

namespace capsim::magnetics::testing {

using Real = long double;

// Adaptive Gauss-Kronrod (7, 15) of a two-component integrand over [lo, hi]. Stops splitting an
// interval when its |K15 - G7| (max over components) is below abs_tol * (its length / total), or
// below the rounding floor 100 eps * integral of |f| over it (else a tolerance finer than the
// rounding of a sharp peak would split it down to max_depth).
// At most max_pieces intervals are examined (a guard: every case in the tests needs < 1e4).
template <typename Integrand>
std::pair<Real, Real> IntegrateGk15(const Integrand& f, Real lo, Real hi, Real abs_tol,
                                    int max_depth = 60, long max_pieces = 2000000) {
  static const Real kXk[8] = {0.991455371120812639206854697526329L, 0.949107912342758524526189684047851L,
                              0.864864423359769072789712788640926L, 0.741531185599394439863864773280788L,
                              0.586087235467691130294144845693013L, 0.405845151377397166906606412076961L,
                              0.207784955007898467600689403773245L, 0.0L};
  static const Real kWk[8] = {0.022935322010529224963732008058970L, 0.063092092629978553290700663189204L,
                              0.104790010322250183839876322541518L, 0.140653259715525918745189590510238L,
                              0.169004726639267902826583426598550L, 0.190350578064785409913256402421014L,
                              0.204432940075298892414161999234649L, 0.209482141084727828012999174891714L};
  static const Real kWg[4] = {0.129484966168869693270611432679082L, 0.279705391489276667901467771423780L,
                              0.381830050505118944950369775488975L, 0.417959183673469387755102040816327L};
  struct Piece {
    Real lo, hi;
    int depth;
  };
  std::vector<Piece> stack{{lo, hi, 0}};
  Real sum0 = 0, sum1 = 0;
  const Real total = hi - lo;
  long pieces = 0;
  while (!stack.empty()) {
    ++pieces;
    const Piece piece = stack.back();
    stack.pop_back();
    const Real c = 0.5L * (piece.lo + piece.hi), h = 0.5L * (piece.hi - piece.lo);
    Real k0 = 0, k1 = 0, g0 = 0, g1 = 0, kabs = 0;
    for (int i = 0; i < 8; ++i) {
      if (i == 7) {
        const std::pair<Real, Real> v = f(c);
        k0 += kWk[7] * v.first;
        k1 += kWk[7] * v.second;
        kabs += kWk[7] * (std::fabs(v.first) + std::fabs(v.second));
        g0 += kWg[3] * v.first;
        g1 += kWg[3] * v.second;
        continue;
      }
      const std::pair<Real, Real> vm = f(c - h * kXk[i]);
      const std::pair<Real, Real> vp = f(c + h * kXk[i]);
      k0 += kWk[i] * (vm.first + vp.first);
      k1 += kWk[i] * (vm.second + vp.second);
      kabs += kWk[i] * (std::fabs(vm.first) + std::fabs(vp.first) + std::fabs(vm.second) +
                        std::fabs(vp.second));
      if (i % 2 == 1) {  // the Gauss nodes are the odd Kronrod nodes
        g0 += kWg[i / 2] * (vm.first + vp.first);
        g1 += kWg[i / 2] * (vm.second + vp.second);
      }
    }
    k0 *= h, k1 *= h, g0 *= h, g1 *= h, kabs *= h;
    const Real err = std::max(std::fabs(k0 - g0), std::fabs(k1 - g1));
    const Real rounding_floor = 100 * std::numeric_limits<Real>::epsilon() * kabs;
    if (err <= abs_tol * (2 * h / total) || err <= rounding_floor || piece.depth >= max_depth ||
        pieces >= max_pieces) {
      sum0 += k0;
      sum1 += k1;
    } else {
      stack.push_back({piece.lo, c, piece.depth + 1});
      stack.push_back({c, piece.hi, piece.depth + 1});
    }
  }
  return {sum0, sum1};
}

struct ReferenceCylinder {
  Real radius;     // a, m
  Real length;     // 2 b, m
  Real remanence;  // Br, T
};

// (B_rho, B_z) at (rho >= 0, z), T. rel_tol is relative to the integral of |integrand|.
inline std::pair<Real, Real> ReferenceFieldRhoZ(const ReferenceCylinder& m, Real rho, Real z,
                                                Real rel_tol = 1e-15L) {
  const Real a = m.radius, b = 0.5L * m.length;
  const Real pi = 3.141592653589793238462643383279503L;
  auto integrand = [&](Real phi) -> std::pair<Real, Real> {
    const Real c = std::cos(phi);
    const Real s_half = std::sin(0.5L * phi);
    const Real one_minus_c = 2 * s_half * s_half;
    const Real q2 = (rho - a) * (rho - a) + 2 * a * rho * one_minus_c;
    const Real sp = std::sqrt(q2 + (z + b) * (z + b));
    const Real sm = std::sqrt(q2 + (z - b) * (z - b));
    const Real f_rho = c * 4 * z * b / (sm * sp * (sm + sp));
    // (z+b)/S+ - (z-b)/S- with x / sqrt(x^2 + q^2) = sgn(x) - sgn(x) q^2 / (S (S + |x|)): far
    // out the two ratios agree to ~q^2 / z^2, which would otherwise be lost to rounding.
    const Real xp = z + b, xm = z - b;
    const Real sgn_p = xp < 0 ? -1 : 1, sgn_m = xm < 0 ? -1 : 1;
    const Real bracket = (sgn_p - sgn_m) + q2 * (sgn_m / (sm * (sm + std::fabs(xm))) -
                                                 sgn_p / (sp * (sp + std::fabs(xp))));
    const Real f_z = ((a - rho) + rho * one_minus_c) / q2 * bracket;
    return {f_rho, f_z};
  };
  auto abs_integrand = [&](Real phi) -> std::pair<Real, Real> {
    const std::pair<Real, Real> v = integrand(phi);
    return {std::fabs(v.first) + std::fabs(v.second), 0};
  };
  // Scale for the absolute tolerance: a looser pass over |integrand|.
  const Real scale = IntegrateGk15(abs_integrand, 0, pi, 1e-6L * pi / a).first;
  const std::pair<Real, Real> v = IntegrateGk15(integrand, 0, pi, rel_tol * scale);
  const Real k = m.remanence * a / (2 * pi);
  return {k * v.first, k * v.second};
}

// The same with the z' integral done numerically too (nested adaptive G-K); slow, for a few points.
inline std::pair<Real, Real> ReferenceFieldDoubleQuadrature(const ReferenceCylinder& m, Real rho,
                                                            Real z, Real rel_tol = 1e-13L) {
  const Real a = m.radius, b = 0.5L * m.length;
  const Real pi = 3.141592653589793238462643383279503L;
  auto outer = [&](Real phi) -> std::pair<Real, Real> {
    const Real c = std::cos(phi);
    const Real q2 = rho * rho + a * a - 2 * a * rho * c;
    auto inner = [&](Real zp) -> std::pair<Real, Real> {
      const Real zeta = z - zp;
      const Real d2 = q2 + zeta * zeta;
      const Real inv_d3 = 1 / (d2 * std::sqrt(d2));
      return {c * zeta * inv_d3, (a - rho * c) * inv_d3};
    };
    return IntegrateGk15(inner, -b, b, rel_tol / a);
  };
  const std::pair<Real, Real> v = IntegrateGk15(outer, 0, pi, rel_tol * pi / a);
  const Real k = m.remanence * a / (2 * pi);
  return {k * v.first, k * v.second};
}

}  // namespace capsim::magnetics::testing
