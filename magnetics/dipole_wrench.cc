// Dipole-dipole wrench and its Jacobian.
//
// With k = mu0 |m_a| |m_c| / (4 pi), r = |p|, p^ = p / r, a = ma_hat, c = mc_hat,
// D = 3 p^ p^T - I, Z = I - 5 p^ p^T, G = I - p^ p^T (so d p^ / dp = G / r):
//   b_a   = k / (|m_c| r^3) D a                                   field of the EPM dipole at p
//   f     = grad(m_c . b_a) = 3k / r^4 (a c^T + c a^T + (c^T Z a) I) p^                  (13)
//   tau   = m_c x b_a       = k / r^3  c x (D a)                                           (14)
// Writing f = 3k r^-4 v with v = a (c.p^) + c (a.p^) + ((c.a) - 5 (c.p^)(a.p^)) p^ and
// differentiating term by term gives the printed blocks (30)-(32), (34), (35). For the torque,
// d(D a)/dp = (3 / r) (p^ a^T G + (a.p^) G) and d(r^-3)/dp = -3 r^-4 p^T, hence
//   T_p = 3k / r^4 [ S(c) (p^ a^T G + (p^.a) G) + S(D a) c p^T ]
// which is eq. (33) with the missing 1/r^3 on its second term restored (docs/magnetics.md).
#include "magnetics/dipole_wrench.h"

#include <Eigen/Geometry>
#include <cmath>

#include "common/skew.h"

namespace capsim::magnetics {
namespace {

// Quantities shared by the wrench and its Jacobian.
struct DipoleTerms {
  double k;            // mu0 |m_a| |m_c| / (4 pi), N m^4
  double r;            // |p|, m
  Eigen::Vector3d ph;  // p^
  double sa, sc, ca;   // a.p^, c.p^, c.a
  Eigen::Vector3d Da;  // D a
};

DipoleTerms MakeTerms(const MagnetPair& magnets, const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                      const Eigen::Vector3d& c) {
  DipoleTerms t;
  t.k = kMu0 / (4 * kPi) * DipoleMomentMagnitude(magnets.epm) *
        DipoleMomentMagnitude(magnets.capsule);
  t.r = p.norm();
  t.ph = p / t.r;
  t.sa = a.dot(t.ph);
  t.sc = c.dot(t.ph);
  t.ca = c.dot(a);
  t.Da = 3 * t.sa * t.ph - a;
  return t;
}

Wrench WrenchFromTerms(const DipoleTerms& t, const Eigen::Vector3d& a, const Eigen::Vector3d& c) {
  const double r2 = t.r * t.r;
  const double kf = 3 * t.k / (r2 * r2);
  const double kt = t.k / (r2 * t.r);
  // (a c^T + c a^T + (c^T Z a) I) p^ expanded, c^T Z a = c.a - 5 (c.p^)(a.p^)
  Wrench w;
  w.force = kf * (t.sc * a + t.sa * c + (t.ca - 5 * t.sc * t.sa) * t.ph);
  w.torque = kt * c.cross(t.Da);
  return w;
}

}  // namespace

Wrench CalcDipoleWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat) {
  return WrenchFromTerms(MakeTerms(magnets, p, ma_hat, mc_hat), ma_hat, mc_hat);
}

void CalcDipoleWrenchAndJacobian(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                 const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                                 Wrench* wrench, WrenchJacobian* J_F) {
  const Eigen::Vector3d& a = ma_hat;
  const Eigen::Vector3d& c = mc_hat;
  const DipoleTerms t = MakeTerms(magnets, p, a, c);
  if (wrench != nullptr) *wrench = WrenchFromTerms(t, a, c);
  if (J_F == nullptr) return;

  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d PP = t.ph * t.ph.transpose();
  const Eigen::Matrix3d Z = I - 5 * PP;
  const Eigen::Matrix3d D = 3 * PP - I;
  const Eigen::Matrix3d G = I - PP;
  const double r2 = t.r * t.r;
  const double r4 = r2 * r2;
  const double k3r4 = 3 * t.k / r4;
  const double k3r5 = k3r4 / t.r;
  const double kr3 = t.k / (r2 * t.r);
  const Eigen::Matrix3d Sc = Skew(c);

  // eq. (30)
  J_F->block<3, 3>(0, 0) = k3r5 * (a * c.transpose() * Z + c * a.transpose() * Z + t.ca * Z -
                                   5 * t.sa * t.ph * c.transpose() * G -
                                   5 * t.sc * t.ph * a.transpose() * G - 5 * t.sc * t.sa * Z);
  // eqs. (31), (32)
  J_F->block<3, 3>(0, 3) = k3r4 * (t.sc * I + c * t.ph.transpose() + t.ph * c.transpose() * Z);
  J_F->block<3, 3>(0, 6) = k3r4 * (a * t.ph.transpose() + t.sa * I + t.ph * a.transpose() * Z);
  // eq. (33), corrected
  J_F->block<3, 3>(3, 0) =
      k3r4 * (Sc * (t.ph * a.transpose() * G + t.sa * G) + Skew(t.Da) * c * t.ph.transpose());
  // eqs. (34), (35)
  J_F->block<3, 3>(3, 3) = kr3 * Sc * D;
  J_F->block<3, 3>(3, 6) = -kr3 * Skew(t.Da);
}

}  // namespace capsim::magnetics
