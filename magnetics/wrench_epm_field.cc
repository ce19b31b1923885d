// EPM field along a free axis vector: derivation in wrench_epm_field.h.
#include "magnetics/wrench_epm_field.h"

#include <cmath>

#include "magnetics/cylinder_field.h"

namespace capsim::magnetics {

EpmLocalPoint MakeEpmLocalPoint(const Eigen::Vector3d& p, const Eigen::Vector3d& a) {
  EpmLocalPoint l;
  l.z = a.dot(p);
  const Eigen::Vector3d q = p - l.z * a;
  l.rho = q.norm();
  if (l.rho > 0) {
    l.e = q / l.rho;
  } else {
    // on the axis B_rho = 0, so any direction normal to a gives the same field and gradient
    const Eigen::Vector3d u = a.normalized();
    const Eigen::Vector3d t =
        std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    l.e = (t - t.dot(u) * u).normalized();
  }
  return l;
}

Eigen::Vector3d CalcEpmField(const CylinderMagnet& epm, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& a) {
  const EpmLocalPoint l = MakeEpmLocalPoint(p, a);
  const Eigen::Vector2d b = CalcCylinderFieldRhoZ(epm, l.rho, l.z);
  return b.x() * l.e + b.y() * a;
}

void CalcEpmFieldAndGradient(const CylinderMagnet& epm, const Eigen::Vector3d& p,
                             const Eigen::Vector3d& a, Eigen::Vector3d* B, Eigen::Matrix3d* gradB) {
  const EpmLocalPoint l = MakeEpmLocalPoint(p, a);
  Eigen::Vector3d B_L;
  Eigen::Matrix3d g_L;
  CalcCylinderFieldAndGradient(epm, Eigen::Vector3d(l.rho, 0, l.z), &B_L, &g_L);
  *B = B_L.x() * l.e + B_L.z() * a;
  const double beta = g_L(1, 1);
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - a * a.transpose();
  const Eigen::RowVector3d eP = l.e.transpose() * P;
  *gradB = beta * P + (g_L(0, 0) - beta) * l.e * eP + g_L(0, 2) * l.e * a.transpose() +
           a * (g_L(2, 0) * eP + g_L(2, 2) * a.transpose());
}

}  // namespace capsim::magnetics
