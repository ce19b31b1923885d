// Closed-form flux density of a uniformly, axially magnetized cylinder.
//
// The magnet (radius a = R, half-length b = L/2, magnetization M = Br/mu0 along z) is the ideal
// solenoid of surface current K = M x n = M e_phi on its side wall, so B = mu0 (H + M) everywhere,
// inside included. Integrating Biot-Savart over that sheet (eq. (2) of the paper) gives
// (Derby & Olbert, Am. J. Phys. 78, 229 (2010), eqs. (3)-(4); Caciagli et al., JMMM 456 (2018)):
//   z± = z ± b,  D±^2 = z±^2 + (a + rho)^2,  kc±^2 = (z±^2 + (a - rho)^2) / D±^2,
//   alpha± = a / D±,  beta± = z± / D±,  gamma = (a - rho) / (a + rho),  B0 = Br / pi,
//   B_rho = B0 [alpha+ cel(kc+, 1, 1, -1) - alpha- cel(kc-, 1, 1, -1)],
//   B_z   = B0 a / (a + rho) [beta+ cel(kc+, gamma^2, 1, gamma) - beta- cel(kc-, gamma^2, 1, gamma)].
// At rho = a, gamma = 0 and cel's p = 0 branch gives the mean of the inner and outer B_z (the
// value on the current sheet). On the axis kc = 1, gamma = 1 and B_rho = 0.
//
// Derivatives: B_rho is run through cel on forward-mode jets in (rho, z); F = B_rho / rho and its
// w = rho^2 derivatives follow from
//   F_w = (f_rho - F) / (2 rho^2),  F_wz = (f_rhoz - F_z) / (2 rho^2),
//   F_ww = (f_rhorho - 6 rho F_w) / (4 rho^3),
// (f = B_rho), which lose about eps * l / rho relative near the axis (l: distance to an edge ring);
// the dispatcher switches to the axis series there (cylinder_field.cc).
#include "magnetics/cel.h"
#include "magnetics/cylinder_axisymmetric.h"
#include "magnetics/cylinder_jet.h"

namespace capsim::magnetics::cylinder_internal {
namespace {

template <typename T>
T Brho(double a, double b, double b0, const T& rho, const T& z) {
  using std::sqrt;
  const T zp = z + T(b);
  const T zm = z - T(b);
  const T apr = T(a) + rho;
  const T amr = T(a) - rho;
  const T apr2 = apr * apr;
  const T amr2 = amr * amr;
  const T dp2 = zp * zp + apr2;
  const T dm2 = zm * zm + apr2;
  const T dp = sqrt(dp2);
  const T dm = sqrt(dm2);
  const T kcp = sqrt(zp * zp + amr2) / dp;
  const T kcm = sqrt(zm * zm + amr2) / dm;
  const T one(1.0);
  const T cp = CelGeneric<T>(kcp, one, one, T(-1.0));
  const T cm = CelGeneric<T>(kcm, one, one, T(-1.0));
  return (b0 * a) * (cp / dp - cm / dm);
}

}  // namespace

double ClosedFormBrho(const CylinderMagnet& magnet, double rho, double z) {
  if (rho == 0) return 0.0;  // exact on the axis
  return Brho<double>(magnet.radius, 0.5 * magnet.length, magnet.remanence / kPi, rho, z);
}

double ClosedFormBz(const CylinderMagnet& magnet, double rho, double z) {
  const double a = magnet.radius;
  const double b = 0.5 * magnet.length;
  const double b0 = magnet.remanence / kPi;
  const double zp = z + b;
  const double zm = z - b;
  const double apr = a + rho;
  const double amr = a - rho;
  const double dp = std::sqrt(zp * zp + apr * apr);
  const double dm = std::sqrt(zm * zm + apr * apr);
  const double kcp = std::sqrt(zp * zp + amr * amr) / dp;
  const double kcm = std::sqrt(zm * zm + amr * amr) / dm;
  const double gamma = amr / apr;
  const double p = gamma * gamma;
  return b0 * a / apr *
         (zp / dp * Cel(kcp, p, 1.0, gamma) - zm / dm * Cel(kcm, p, 1.0, gamma));
}

template <int kOrder>
AxisymmetricJet ClosedFormJet(const CylinderMagnet& magnet, double rho, double z) {
  AxisymmetricJet out;
  out.G = ClosedFormBz(magnet, rho, z);
  const double a = magnet.radius;
  const double b = 0.5 * magnet.length;
  const double b0 = magnet.remanence / kPi;
  const double inv_rho = 1.0 / rho;
  if constexpr (kOrder == 0) {
    out.F = Brho<double>(a, b, b0, rho, z) * inv_rho;
  } else {
    using J = Jet<kOrder>;
    const J f = Brho<J>(a, b, b0, J::Variable(rho, 0), J::Variable(z, 1));
    const double inv_rho2 = inv_rho * inv_rho;
    out.F = f.v * inv_rho;
    out.F_z = f.d1 * inv_rho;
    out.F_w = 0.5 * (f.d0 - out.F) * inv_rho2;
    if constexpr (kOrder == 2) {
      out.F_zz = f.h11 * inv_rho;
      out.F_wz = 0.5 * (f.h01 - out.F_z) * inv_rho2;
      out.F_ww = 0.25 * (f.h00 - 6.0 * rho * out.F_w) * inv_rho2 * inv_rho;
    }
  }
  return out;
}

template AxisymmetricJet ClosedFormJet<0>(const CylinderMagnet&, double, double);
template AxisymmetricJet ClosedFormJet<1>(const CylinderMagnet&, double, double);
template AxisymmetricJet ClosedFormJet<2>(const CylinderMagnet&, double, double);

}  // namespace capsim::magnetics::cylinder_internal
