// Near-axis series of the cylinder field.
//
// In a current-free region an axisymmetric field is fixed by its values on the axis,
// h(z) = B_z(0, z). With w = rho^2 (generalized Laplace expansion, e.g. Jackson 3rd ed. ch. 5):
//   B_z    = sum_k (-1)^k h^(2k)(z) w^k / (4^k k!^2)               = h - h'' w/4 + h'''' w^2/64 ...
//   B_rho  = rho sum_k (-1)^(k+1) h^(2k+1)(z) w^k / (2^(2k+1) k! (k+1)!)
//   so F = B_rho / rho = -h'/2 + h''' w/16 - h^(5) w^2/384 ...
// For the solenoid h(z) = (Br/2) [g(z + b) - g(z - b)], g(x) = x / sqrt(x^2 + a^2), which is
// analytic on the real line (inside the magnet too: there B = mu0 (H + M) is still curl- and
// divergence-free). Its Taylor coefficients come from the power rule for s = u^(-1/2),
// u(t) = (x0 + t)^2 + a^2:  n u0 s_n = (1/2 - n) u1 s_(n-1) + (1 - n) s_(n-2), then g_n = x0 s_n +
// s_(n-1). The series keeps terms to w^2; its relative truncation error is ~(rho / l)^4, l the
// distance from (0, z) to the nearest edge ring (the nearest singularity of h in the complex plane).
#include <cmath>

#include "magnetics/cylinder_axisymmetric.h"

namespace capsim::magnetics::cylinder_internal {
namespace {

constexpr int kMaxDerivative = 7;

// Taylor coefficients g_n = g^(n)(x0) / n!, n = 0..kMaxDerivative, of x / sqrt(x^2 + a^2), except
// that g_0 is returned as g(x0) - sign(x0) = -sign(x0) a^2 / (S (S + |x0|)), S = sqrt(x0^2 + a^2):
// far out on the axis h = (Br/2)(g(z+b) - g(z-b)) then loses only ~z/b eps instead of (z/a)^3 eps.
void SheetAxisTaylor(double x0, double a, double* g) {
  const double u0 = x0 * x0 + a * a;
  const double u1 = 2.0 * x0;
  const double inv_u0 = 1.0 / u0;
  double s[kMaxDerivative + 1];
  s[0] = std::sqrt(inv_u0);
  s[1] = -0.5 * u1 * s[0] * inv_u0;
  for (int n = 2; n <= kMaxDerivative; ++n) {
    s[n] = ((0.5 - n) * u1 * s[n - 1] + (1.0 - n) * s[n - 2]) * inv_u0 / n;
  }
  const double sheet = std::sqrt(u0);
  g[0] = (x0 < 0 ? 1.0 : -1.0) * a * a / (sheet * (sheet + std::abs(x0)));
  for (int n = 1; n <= kMaxDerivative; ++n) g[n] = x0 * s[n] + s[n - 1];
}

}  // namespace

template <int kOrder>
AxisymmetricJet AxisSeriesJet(const CylinderMagnet& magnet, double w, double z) {
  const double a = magnet.radius;
  const double b = 0.5 * magnet.length;
  double gp[kMaxDerivative + 1];
  double gm[kMaxDerivative + 1];
  SheetAxisTaylor(z + b, a, gp);
  SheetAxisTaylor(z - b, a, gm);
  // d[n] = h^(n)(z) = n! (Br/2) (g+_n - g-_n).
  double d[kMaxDerivative + 1];
  // The signs that g_0 left out: 1 - 1 = 0 outside the end planes, 2 between them.
  const double sign_gap = (z + b < 0 ? -1.0 : 1.0) - (z - b < 0 ? -1.0 : 1.0);
  double factorial = 1.0;
  for (int n = 0; n <= kMaxDerivative; ++n) {
    if (n > 0) factorial *= n;
    d[n] = 0.5 * magnet.remanence * factorial * (gp[n] - gm[n]);
  }
  d[0] += 0.5 * magnet.remanence * sign_gap;
  // F_k(z), G_k(z): coefficients of w^k; suffix z: their z-derivatives.
  const double f0 = -d[1] / 2, f1 = d[3] / 16, f2 = -d[5] / 384;
  AxisymmetricJet out;
  out.G = d[0] - d[2] * w / 4 + d[4] * w * w / 64;
  out.F = f0 + (f1 + f2 * w) * w;
  if constexpr (kOrder >= 1) {
    const double f0z = -d[2] / 2, f1z = d[4] / 16, f2z = -d[6] / 384;
    out.F_w = f1 + 2 * f2 * w;
    out.F_z = f0z + (f1z + f2z * w) * w;
    if constexpr (kOrder == 2) {
      const double f0zz = -d[3] / 2, f1zz = d[5] / 16, f2zz = -d[7] / 384;
      out.F_ww = 2 * f2;
      out.F_wz = f1z + 2 * f2z * w;
      out.F_zz = f0zz + (f1zz + f2zz * w) * w;
    }
  }
  return out;
}

template AxisymmetricJet AxisSeriesJet<0>(const CylinderMagnet&, double, double);
template AxisymmetricJet AxisSeriesJet<1>(const CylinderMagnet&, double, double);
template AxisymmetricJet AxisSeriesJet<2>(const CylinderMagnet&, double, double);

}  // namespace capsim::magnetics::cylinder_internal
