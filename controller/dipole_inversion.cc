// Point-dipole field inversion in closed form.
//
// B = k / r^3 (3 (p^ . Ez) p^ - Ez), k = mu0 m / (4 pi). With c = cos(theta) = z / r >= 0 and
// sn = sin(theta) = rho / r >= 0:
//   B_z = k / r^3 (3 c^2 - 1),   B_rho = k / r^3 3 c sn,   |B| = k / r^3 sqrt(3 c^2 + 1).
// The direction s = B_z / |B| = (3 c^2 - 1) / sqrt(3 c^2 + 1) fixes c: squaring,
//   9 c^4 - (6 + 3 s^2) c^2 + (1 - s^2) = 0,   c^2 = (2 + s^2 + s sqrt(8 + s^2)) / 6,
// the root whose sign of 3 c^2 - 1 matches that of s (s = 1 on the axis gives c = 1, s = -1 in the
// mid-plane c = 0). Both c^2 and sn^2 = 1 - c^2 suffer cancellation at one end, so each is taken
// from its rationalized form where it is small, using q = 1 - s^2 = B_rho^2 / |B|^2 computed
// directly from B_rho (not from s):
//   c^2  = 2 q / (3 (2 + s^2 - s sqrt(8 + s^2)))    for s < 0   (c^2 <= 1/3)
//   sn^2 = 8 q / (3 (4 - s^2 + s sqrt(8 + s^2)))    for s >= 0  (sn^2 <= 2/3)
// Then r^3 = k sqrt(3 c^2 + 1) / |B|, rho = r sn, z = r c.
#include "controller/dipole_inversion.h"

#include <cmath>

#include "magnetics/cylinder_magnet.h"

namespace capsim::controller {

bool InvertDipoleFieldRhoZ(double moment, double B_rho, double B_z, double* rho, double* z) {
  if (!(std::isfinite(moment) && moment > 0 && std::isfinite(B_rho) && B_rho >= 0 &&
        std::isfinite(B_z))) {
    return false;
  }
  const double B_norm = std::hypot(B_rho, B_z);
  if (!(B_norm > 0)) return false;
  const double s = B_z / B_norm;
  const double q = (B_rho / B_norm) * (B_rho / B_norm);
  const double root = std::sqrt(8 + s * s);
  double c2, sn2;
  if (s < 0) {
    c2 = 2 * q / (3 * (2 + s * s - s * root));
    sn2 = 1 - c2;
  } else {
    sn2 = 8 * q / (3 * (4 - s * s + s * root));
    c2 = 1 - sn2;
  }
  const double k = magnetics::kMu0 * moment / (4 * magnetics::kPi);  // T m^3
  const double r = std::cbrt(k * std::sqrt(3 * c2 + 1) / B_norm);
  *rho = r * std::sqrt(sn2);
  *z = r * std::sqrt(c2);
  return true;
}

}  // namespace capsim::controller
