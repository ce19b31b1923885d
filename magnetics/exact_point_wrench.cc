// Point dipole in the exact EPM field, and its Jacobian.
//
// Wrench: f = gradB^T m, tau = m x B, m = |m_c| c (c = mc_hat), B = B_W(p, a) (wrench_epm_field.h).
//
// Jacobian at unit a = u. Let hessB_i(j, k) = d2 B_i / dp_j dp_k and Hm = sum_i m_i hessB_i
// (symmetric). Then directly
//   F_p = Hm,  F_mc = |m_c| gradB^T,  T_p = S(m) gradB,  T_mc = -|m_c| S(B).
// For the ma columns split a perturbation da into its part normal to u and its part along u.
// * Normal part: a -> u + da_perp is, to first order, the rotation omega = u x da of the EPM, whose
//   field is R B(R^T p): dB = omega x B - gradB (omega x p) and
//   d gradB = S(omega) gradB - gradB S(omega) - sum_k d_k gradB (omega x p)_k, hence
//     dB/da|perp = (-S(B) + gradB S(p)) S(u)
//     df/da|perp = (gradB^T S(m) - S(f) + Hm S(p)) S(u).
// * Along u: a = s u in the explicit formula. At s = 1, d rho / ds = 0 for every p, and
//     dB_W/ds = H(p) = z gradB u + (B_z - 2 z beta) u,      z = u.p, B_z = u.B, beta = B_rho / rho
//   so dB/da|par = H u^T and df/da|par = (dH/dp)^T m u^T with
//     (dH/dp)^T m = (u.f) u + z Hm u + (u.m) (gradB^T u - 2 beta u - 2 z grad beta),
//     grad beta = dbeta/drho e + dbeta/dz u.
// All of it is evaluated in the local frame L = [e, u x e, u] at p_L = (rho, 0, z), where the
// Cartesian derivatives give beta = dB_y/dy, dbeta/drho = d2 B_x / dy2, dbeta/dz = d2 B_y / dy dz,
// none of which divides by rho. T_ma = S(m) dB/da.
#include "magnetics/exact_point_wrench.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "magnetics/cylinder_field.h"
#include "magnetics/wrench_epm_field.h"
#include "common/skew.h"

namespace capsim::magnetics {

Wrench CalcExactPointWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat) {
  Eigen::Vector3d B;
  Eigen::Matrix3d gradB;
  CalcEpmFieldAndGradient(magnets.epm, p, ma_hat, &B, &gradB);
  const Eigen::Vector3d m = DipoleMomentMagnitude(magnets.capsule) * mc_hat;
  return Wrench{gradB.transpose() * m, m.cross(B)};
}

bool CalcExactPointWrenchAndJacobian(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                     const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                                     Wrench* wrench, WrenchJacobian* J_F) {
  const Eigen::Vector3d& u = ma_hat;
  if (!(std::abs(u.norm() - 1) <= kExactPointUnitTolerance)) return false;
  const double mc_norm = DipoleMomentMagnitude(magnets.capsule);
  const Eigen::Vector3d m = mc_norm * mc_hat;

  const EpmLocalPoint l = MakeEpmLocalPoint(p, u);
  Eigen::Matrix3d R;  // columns: e, u x e, u (world from local)
  R.col(0) = l.e;
  R.col(1) = u.cross(l.e);
  R.col(2) = u;
  Eigen::Vector3d B_L;
  Eigen::Matrix3d g_L;
  std::array<Eigen::Matrix3d, 3> h_L;
  CalcCylinderFieldHessian(magnets.epm, Eigen::Vector3d(l.rho, 0, l.z), &B_L, &g_L, &h_L);

  const Eigen::Vector3d B = R * B_L;
  const Eigen::Matrix3d gradB = R * g_L * R.transpose();
  const Eigen::Vector3d m_L = R.transpose() * m;
  const Eigen::Matrix3d Hm =
      R * (m_L.x() * h_L[0] + m_L.y() * h_L[1] + m_L.z() * h_L[2]) * R.transpose();
  const Eigen::Vector3d f = gradB.transpose() * m;
  if (wrench != nullptr) *wrench = Wrench{f, m.cross(B)};
  if (J_F == nullptr) return true;

  const double z = l.z;
  const double beta = g_L(1, 1);
  const double dbeta_drho = h_L[0](1, 1);
  const double dbeta_dz = h_L[1](1, 2);
  const Eigen::Vector3d grad_beta = dbeta_drho * l.e + dbeta_dz * u;
  const Eigen::Matrix3d Su = Skew(u);
  const Eigen::Matrix3d Sm = Skew(m);
  const Eigen::Matrix3d Sp = Skew(p);

  const Eigen::Vector3d H = z * (gradB * u) + (B_L.z() - 2 * z * beta) * u;
  const Eigen::Matrix3d dB_da = (gradB * Sp - Skew(B)) * Su + H * u.transpose();
  const Eigen::Vector3d K = u.dot(f) * u + z * (Hm * u) +
                            u.dot(m) * (gradB.transpose() * u - 2 * beta * u - 2 * z * grad_beta);
  const Eigen::Matrix3d df_da =
      (gradB.transpose() * Sm - Skew(f) + Hm * Sp) * Su + K * u.transpose();

  J_F->block<3, 3>(0, 0) = Hm;
  J_F->block<3, 3>(0, 3) = df_da;
  J_F->block<3, 3>(0, 6) = mc_norm * gradB.transpose();
  J_F->block<3, 3>(3, 0) = Sm * gradB;
  J_F->block<3, 3>(3, 3) = Sm * dB_da;
  J_F->block<3, 3>(3, 6) = -mc_norm * Skew(B);
  return true;
}

}  // namespace capsim::magnetics
