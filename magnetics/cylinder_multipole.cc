// Exterior multipole expansion of the cylinder field (the far-field branch).
//
// Outside the sphere r = sqrt(a^2 + b^2) that encloses the magnet, B = grad chi with
// chi = -sum_n a_n P_n(u) / ((n + 1) r^(n+1)), u = z / r, odd n only (the magnet is symmetric
// under z -> -z with M even). Then B_r = a_n P_n / r^(n+2), B_theta = a_n sin(theta) P_n' /
// ((n+1) r^(n+2)), and in the variables of cylinder_axisymmetric.h
//   F_n = a_n (P_n + u P_n' / (n+1)) / r^(n+3),   G_n = a_n (u P_n - (1 - u^2) P_n' / (n+1)) / r^(n+2),
// with (1 - u^2) P_n' = n (P_(n-1) - u P_n). Both are polynomials in u over powers of r, smooth on
// the axis. The a_n are the coefficients of the on-axis field h(z) = sum_n a_n / z^(n+2), from
// h = (Br/2)[g(z+b) - g(z-b)], g(x) = x (x^2 + a^2)^(-1/2) = sum_k C(-1/2, k) (a/x)^(2k):
//   a_n = Br sum_(k >= 1, j = n + 2 - 2k >= 1) C(-1/2, k) C(-2k, j) a^(2k) b^j.
// n = 1 gives the dipole, a_1 = Br a^2 b = mu0 2 m / (4 pi); n = 3 the octupole,
// a_3 = Br a^2 b (2 b^2 - 3 a^2 / 2) (so for L = 2R: +0.5 (R/r)^2 on the axis, -0.375 in the
// mid-plane relative to the dipole). Derivatives in (w, z) come from forward-mode jets.
#include "magnetics/cylinder_axisymmetric.h"
#include "magnetics/cylinder_jet.h"
#include "magnetics/cylinder_multipole.h"

namespace capsim::magnetics::cylinder_internal {

double MultipoleCoefficient(const CylinderMagnet& magnet, int n) {
  const double a = magnet.radius;
  const double b = 0.5 * magnet.length;
  double sum = 0;
  double c_k = 1.0;  // C(-1/2, k)
  double a2k = 1.0;  // a^(2k)
  for (int k = 1; 2 * k <= n + 1; ++k) {
    c_k *= (-0.5 - (k - 1)) / k;
    a2k *= a * a;
    const int j = n + 2 - 2 * k;
    double binom = 1.0;  // C(-2k, j)
    double bj = 1.0;
    for (int i = 0; i < j; ++i) {
      binom *= (-2.0 * k - i) / (i + 1);
      bj *= b;
    }
    sum += c_k * binom * a2k * bj;
  }
  return magnet.remanence * sum;
}

template <int kOrder>
AxisymmetricJet MultipoleJet(const CylinderMagnet& magnet, double w, double z) {
  using J = Jet<2>;
  const J wj = J::Variable(w, 0);
  const J zj = J::Variable(z, 1);
  const J r = sqrt(wj + zj * zj);
  const J inv_r = 1.0 / r;
  const J u = zj * inv_r;
  const J inv_r2 = inv_r * inv_r;
  // Legendre P_n(u), P_n'(u) by the three-term recurrences, n = 0..2 kMultipoleTerms - 1.
  J p_prev(1.0), p_cur = u;     // P_(n-1), P_n at n = 1
  J dp_prev(0.0), dp_cur(1.0);  // P'_(n-1), P'_n
  J inv_rn2 = inv_r2 * inv_r;   // 1 / r^(n+2) at n = 1
  J f(0.0), g(0.0);
  for (int n = 1; n <= 2 * kMultipoleTerms - 1; n += 2) {
    const double an = MultipoleCoefficient(magnet, n);
    const double inv_np1 = 1.0 / (n + 1);
    f = f + an * ((p_cur + u * dp_cur * inv_np1) * inv_rn2 * inv_r);
    g = g + an * ((u * p_cur - (static_cast<double>(n) * inv_np1) * (p_prev - u * p_cur)) * inv_rn2);
    // Advance by two degrees: n -> n + 1 -> n + 2.
    for (int step = 0; step < 2; ++step) {
      const int m = n + step;
      const J p_next = ((2.0 * m + 1.0) * u * p_cur - static_cast<double>(m) * p_prev) / (m + 1.0);
      const J dp_next = dp_prev + (2.0 * m + 1.0) * p_cur;
      p_prev = p_cur;
      p_cur = p_next;
      dp_prev = dp_cur;
      dp_cur = dp_next;
    }
    inv_rn2 = inv_rn2 * inv_r2;
  }
  AxisymmetricJet out;
  out.G = g.v;
  out.F = f.v;
  if constexpr (kOrder >= 1) {
    out.F_w = f.d0;
    out.F_z = f.d1;
  }
  if constexpr (kOrder == 2) {
    out.F_ww = f.h00;
    out.F_wz = f.h01;
    out.F_zz = f.h11;
  }
  return out;
}

template AxisymmetricJet MultipoleJet<0>(const CylinderMagnet&, double, double);
template AxisymmetricJet MultipoleJet<1>(const CylinderMagnet&, double, double);
template AxisymmetricJet MultipoleJet<2>(const CylinderMagnet&, double, double);

}  // namespace capsim::magnetics::cylinder_internal
