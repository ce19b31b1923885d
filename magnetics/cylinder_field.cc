// Flux density of an axially magnetized cylinder and its first and second spatial derivatives.
//
// The field is axisymmetric: B = (x F, y F, G)(w, z), w = x^2 + y^2 (cylinder_axisymmetric.h).
// With F_w = dF/dw etc. and dw/dx = 2x, the Cartesian derivatives are polynomials in x, y:
//   dBx/dx = F + 2 x^2 F_w,   dBx/dy = 2 x y F_w,   dBx/dz = x F_z,   dBz/dx = 2 x G_w = x F_z,
//   dBz/dz = G_z = -2 F - 2 w F_w                                     (curl, div free: G from F)
// and, differentiating once more (fully symmetric in the three indices, traceless in each pair),
//   d2Bx/dx2 = 6 x F_w + 4 x^3 F_ww,  d2Bx/dxdy = 2 y F_w + 4 x^2 y F_ww,  d2Bx/dxdz = F_z + 2 x^2 F_wz,
//   d2Bx/dy2 = 2 x F_w + 4 x y^2 F_ww, d2Bx/dydz = 2 x y F_wz,           d2Bx/dz2 = x F_zz,
//   d2Bz/dz2 = -2 F_z - 2 w F_wz   (and x <-> y for By).
// No 1/rho appears, so the axis needs no special case here; F and its derivatives come from one of
// three evaluations (chosen by measured error, tests/magnetics/cylinder_field_test.cc):
//   r >= kFarFieldRatio * sqrt(R^2 + L^2/4): multipole series (the closed form loses ~(r/R)^3 eps
//       there to the cancellation of its two end terms);
//   rho < kAxisSeriesRatio * l, l = distance from (0, z) to the nearest edge ring: axis series (the
//       closed form's F_w, F_ww lose ~eps l / rho, the series is off by ~(rho / l)^4);
//   otherwise the closed form (Derby & Olbert 2010) with forward-mode jets.
#include "magnetics/cylinder_field.h"

#include <cmath>
#include <limits>

#include "magnetics/cylinder_axisymmetric.h"
#include "magnetics/cylinder_multipole.h"

namespace capsim::magnetics {
namespace {

using cylinder_internal::AxisymmetricJet;

using cylinder_internal::kAxisSeriesRatio;
using cylinder_internal::kFarFieldRatio;
// IsFieldDefined: excluded tube around each edge ring, in units of R.
constexpr double kEdgeExclusion = 1e-12;

template <int kOrder>
AxisymmetricJet EvaluateJet(const CylinderMagnet& magnet, double w, double z) {
  const double a = magnet.radius;
  const double b = 0.5 * magnet.length;
  const double r2 = w + z * z;
  if (r2 >= kFarFieldRatio * kFarFieldRatio * (a * a + b * b)) {
    return cylinder_internal::MultipoleJet<kOrder>(magnet, w, z);
  }
  const double dz_edge = std::abs(z) - b;
  const double l2 = a * a + dz_edge * dz_edge;
  if (w < kAxisSeriesRatio * kAxisSeriesRatio * l2) {
    return cylinder_internal::AxisSeriesJet<kOrder>(magnet, w, z);
  }
  return cylinder_internal::ClosedFormJet<kOrder>(magnet, std::sqrt(w), z);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d FieldFromJet(const AxisymmetricJet& j, double x, double y) {
  return Eigen::Vector3d(x * j.F, y * j.F, j.G);
}

Eigen::Matrix3d GradientFromJet(const AxisymmetricJet& j, double x, double y) {
  const double w = x * x + y * y;
  const double two_fw = 2.0 * j.F_w;
  Eigen::Matrix3d g;
  g(0, 0) = j.F + two_fw * x * x;
  g(1, 1) = j.F + two_fw * y * y;
  g(0, 1) = g(1, 0) = two_fw * x * y;
  g(0, 2) = g(2, 0) = x * j.F_z;
  g(1, 2) = g(2, 1) = y * j.F_z;
  g(2, 2) = -2.0 * j.F - two_fw * w;
  return g;
}

std::array<Eigen::Matrix3d, 3> HessianFromJet(const AxisymmetricJet& j, double x, double y) {
  const double w = x * x + y * y;
  const double fw = j.F_w, fww = j.F_ww, fwz = j.F_wz, fz = j.F_z, fzz = j.F_zz;
  // t[a][b][c] = d2 B_a / dp_b dp_c is symmetric in all indices: fill the 10 distinct values.
  const double xxx = 6.0 * x * fw + 4.0 * x * x * x * fww;
  const double yyy = 6.0 * y * fw + 4.0 * y * y * y * fww;
  const double xxy = 2.0 * y * fw + 4.0 * x * x * y * fww;
  const double xyy = 2.0 * x * fw + 4.0 * x * y * y * fww;
  const double xxz = fz + 2.0 * x * x * fwz;
  const double yyz = fz + 2.0 * y * y * fwz;
  const double xyz = 2.0 * x * y * fwz;
  const double xzz = x * fzz;
  const double yzz = y * fzz;
  const double zzz = -2.0 * fz - 2.0 * w * fwz;
  std::array<Eigen::Matrix3d, 3> h;
  h[0] << xxx, xxy, xxz,  //
      xxy, xyy, xyz,      //
      xxz, xyz, xzz;
  h[1] << xxy, xyy, xyz,  //
      xyy, yyy, yyz,      //
      xyz, yyz, yzz;
  h[2] << xxz, xyz, xzz,  //
      xyz, yyz, yzz,      //
      xzz, yzz, zzz;
  return h;
}

}  // namespace

bool IsFieldDefined(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E) {
  if (!IsValid(magnet) || !p_EoQ_E.allFinite()) return false;
  const double rho = std::hypot(p_EoQ_E.x(), p_EoQ_E.y());
  const double d_rho = rho - magnet.radius;
  const double d_z = std::abs(p_EoQ_E.z()) - 0.5 * magnet.length;
  const double tube = kEdgeExclusion * magnet.radius;
  return d_rho * d_rho + d_z * d_z > tube * tube;
}

Eigen::Vector3d CalcCylinderField(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E) {
  if (!IsFieldDefined(magnet, p_EoQ_E)) return Eigen::Vector3d::Constant(kNaN);
  const double x = p_EoQ_E.x(), y = p_EoQ_E.y();
  return FieldFromJet(EvaluateJet<0>(magnet, x * x + y * y, p_EoQ_E.z()), x, y);
}

void CalcCylinderFieldAndGradient(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E,
                                  Eigen::Vector3d* B_Q_E, Eigen::Matrix3d* gradB_Q_E) {
  if (!IsFieldDefined(magnet, p_EoQ_E)) {
    if (B_Q_E) B_Q_E->setConstant(kNaN);
    if (gradB_Q_E) gradB_Q_E->setConstant(kNaN);
    return;
  }
  const double x = p_EoQ_E.x(), y = p_EoQ_E.y();
  const AxisymmetricJet j = EvaluateJet<1>(magnet, x * x + y * y, p_EoQ_E.z());
  if (B_Q_E) *B_Q_E = FieldFromJet(j, x, y);
  if (gradB_Q_E) *gradB_Q_E = GradientFromJet(j, x, y);
}

Eigen::Matrix3d CalcCylinderFieldGradient(const CylinderMagnet& magnet,
                                          const Eigen::Vector3d& p_EoQ_E) {
  Eigen::Matrix3d gradB;
  CalcCylinderFieldAndGradient(magnet, p_EoQ_E, nullptr, &gradB);
  return gradB;
}

void CalcCylinderFieldHessian(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E,
                              Eigen::Vector3d* B_Q_E, Eigen::Matrix3d* gradB_Q_E,
                              std::array<Eigen::Matrix3d, 3>* hessB_Q_E) {
  if (!IsFieldDefined(magnet, p_EoQ_E)) {
    if (B_Q_E) B_Q_E->setConstant(kNaN);
    if (gradB_Q_E) gradB_Q_E->setConstant(kNaN);
    if (hessB_Q_E) {
      for (Eigen::Matrix3d& h : *hessB_Q_E) h.setConstant(kNaN);
    }
    return;
  }
  const double x = p_EoQ_E.x(), y = p_EoQ_E.y();
  const AxisymmetricJet j = EvaluateJet<2>(magnet, x * x + y * y, p_EoQ_E.z());
  if (B_Q_E) *B_Q_E = FieldFromJet(j, x, y);
  if (gradB_Q_E) *gradB_Q_E = GradientFromJet(j, x, y);
  if (hessB_Q_E) *hessB_Q_E = HessianFromJet(j, x, y);
}

Eigen::Vector2d CalcCylinderFieldRhoZ(const CylinderMagnet& magnet, double rho, double z) {
  rho = std::abs(rho);
  const Eigen::Vector3d B = CalcCylinderField(magnet, Eigen::Vector3d(rho, 0.0, z));
  return Eigen::Vector2d(B.x(), B.z());
}

}  // namespace capsim::magnetics
