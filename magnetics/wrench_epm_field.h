#pragma once
// The EPM field in the world frame for an EPM axis given as a free 3-vector `a`, shared by the
// exact-point and exact wrench models. Private to the wrench models.
//
// The cylinder field is axisymmetric: B = B_rho(rho, z) e_rho + B_z(rho, z) Ez. Writing the axis as
// a free vector a (Ez = a when |a| = 1) gives the explicit formula
//   z = a.p,  q = p - z a,  rho = |q|,  e = q / rho,   B_W(p, a) = B_rho(rho, z) e + B_z(rho, z) a,
// which equals the field for unit a and makes d/da well defined (so J_F has ma columns even though
// only rotations of a are physical). Its p-gradient, with P = I - a a^T, beta = B_rho / rho:
//   dB_W/dp = beta P + (dB_rho/drho - beta) e e^T P + dB_rho/dz e a^T + a (dB_z/drho e^T P +
//   dB_z/dz a^T)
// All (rho, z) partials come from the Cartesian field at the local point (rho, 0, z), where
// gradB = [[dBrho/drho, 0, dBrho/dz], [0, beta, 0], [dBz/drho, 0, dBz/dz]]; beta stays finite on
// the axis (it tends to dBrho/drho there), so nothing divides by rho.
#include <Eigen/Core>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {

// Local cylindrical decomposition of p about the axis a (see above).
struct EpmLocalPoint {
  double rho;         // |p - (a.p) a|, m
  double z;           // a.p, m
  Eigen::Vector3d e;  // unit radial direction; any unit vector normal to a when rho = 0
};
EpmLocalPoint MakeEpmLocalPoint(const Eigen::Vector3d& p, const Eigen::Vector3d& a);

// B_W(p, a), T.
Eigen::Vector3d CalcEpmField(const CylinderMagnet& epm, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& a);

// B_W(p, a) and gradB(i, j) = dB_W,i / dp_j (T/m).
void CalcEpmFieldAndGradient(const CylinderMagnet& epm, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& a, Eigen::Vector3d* B, Eigen::Matrix3d* gradB);

}  // namespace capsim::magnetics
