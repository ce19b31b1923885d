// Finite-finite wrench by side-wall current-sheet quadrature (derivation in exact_wrench.h).
// Capsule magnet frame: axis c (unit), e1, e2 = c x e1 normal to it; a side-wall point at azimuth
// phi and height zeta is r = R n + zeta c with n = cos(phi) e1 + sin(phi) e2 and K = M c x n = M t,
// t = -sin(phi) e1 + cos(phi) e2; dA = R dphi dzeta.
#include "magnetics/exact_wrench.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "magnetics/wrench_epm_field.h"

namespace capsim::magnetics {
namespace {

// Unit e1 normal to c, taken from the configuration itself (the part of p, else of a, normal to c)
// so that the grid turns with a rotated configuration: the result is then rotation-covariant to
// rounding, not merely to quadrature error. If both are parallel to c the configuration is
// axisymmetric about c and any e1 gives the same integral.
Eigen::Vector3d GridReference(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& c) {
  for (const Eigen::Vector3d& v : {p, a, Eigen::Vector3d(Eigen::Vector3d::UnitX()),
                                   Eigen::Vector3d(Eigen::Vector3d::UnitY())}) {
    const Eigen::Vector3d n = v - v.dot(c) * c;
    if (n.squaredNorm() > 1e-20 * v.squaredNorm()) return n.normalized();
  }
  return Eigen::Vector3d::UnitZ();  // unreachable for unit c: X and Y cannot both be parallel to it
}

}  // namespace

Wrench CalcExactWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat) {
  const CylinderMagnet& cap = magnets.capsule;
  const double mc_norm = mc_hat.norm();
  const Eigen::Vector3d c = mc_hat / mc_norm;
  const Eigen::Vector3d e1 = GridReference(p, ma_hat, c);
  const Eigen::Vector3d e2 = c.cross(e1);

  const GaussLegendreRule rule = MakeGaussLegendreRule(magnets.exact_axial_nodes);
  const int n_phi = std::clamp(magnets.exact_azimuthal_nodes, 3, kMaxExactAzimuthalNodes);
  const double dphi = 2 * kPi / n_phi;

  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
  for (int j = 0; j < n_phi; ++j) {
    // half-step offset: no node sits on e1 for any special alignment of the grid
    const double phi = (j + 0.5) * dphi;
    const double cs = std::cos(phi), sn = std::sin(phi);
    const Eigen::Vector3d n = cs * e1 + sn * e2;
    const Eigen::Vector3d t = -sn * e1 + cs * e2;
    Eigen::Vector3d f_ring = Eigen::Vector3d::Zero();
    Eigen::Vector3d tau_ring = Eigen::Vector3d::Zero();
    for (int i = 0; i < rule.n; ++i) {
      const double zeta = 0.5 * cap.length * rule.x[i];
      const Eigen::Vector3d r = cap.radius * n + zeta * c;
      const Eigen::Vector3d dF = rule.w[i] * t.cross(CalcEpmField(magnets.epm, p + r, ma_hat));
      f_ring += dF;
      tau_ring += r.cross(dF);
    }
    f += f_ring;
    tau += tau_ring;
  }
  // |M| R dphi (L / 2): sheet current density, arc element and the Gauss map [-1, 1] -> [-L/2, L/2]
  const double scale = cap.remanence / kMu0 * mc_norm * cap.radius * dphi * 0.5 * cap.length;
  return Wrench{scale * f, scale * tau};
}

}  // namespace capsim::magnetics
