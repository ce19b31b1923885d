// Point-dipole flux density and its first two derivatives.
//
// B = k (3 (m.p) p / r^5 - m / r^3), k = mu0 / (4 pi), r = |p|. Differentiating,
//   dB_i/dp_j = 3k / r^5 [m_i p_j + m_j p_i + (m.p) delta_ij - 5 (m.p) p_i p_j / r^2],
//   d2B_i/dp_j dp_k = 3k / r^5 [m_i delta_jk + m_j delta_ik + m_k delta_ij
//                     - 5 / r^2 (m_i p_j p_k + m_j p_i p_k + m_k p_i p_j
//                                + (m.p)(delta_ij p_k + delta_ik p_j + delta_jk p_i))
//                     + 35 (m.p) p_i p_j p_k / r^4],
// both symmetric in all their indices and traceless (B = grad of a harmonic potential).
// p = 0 gives inf/nan; never throws.
#include "magnetics/dipole_field.h"

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {
namespace {
constexpr double kMu0Over4Pi = kMu0 / (4.0 * kPi);
}  // namespace

Eigen::Vector3d CalcDipoleField(const Eigen::Vector3d& m, const Eigen::Vector3d& p) {
  const double r2 = p.squaredNorm();
  const double inv_r2 = 1.0 / r2;
  const double inv_r3 = inv_r2 / std::sqrt(r2);
  return kMu0Over4Pi * inv_r3 * (3.0 * m.dot(p) * inv_r2 * p - m);
}

Eigen::Matrix3d CalcDipoleFieldGradient(const Eigen::Vector3d& m, const Eigen::Vector3d& p) {
  const double r2 = p.squaredNorm();
  const double inv_r2 = 1.0 / r2;
  const double c = 3.0 * kMu0Over4Pi * inv_r2 * inv_r2 / std::sqrt(r2);
  const double mp = m.dot(p);
  Eigen::Matrix3d g = m * p.transpose() + p * m.transpose() - 5.0 * mp * inv_r2 * p * p.transpose();
  g.diagonal().array() += mp;
  return c * g;
}

std::array<Eigen::Matrix3d, 3> CalcDipoleFieldHessian(const Eigen::Vector3d& m,
                                                      const Eigen::Vector3d& p) {
  const double r2 = p.squaredNorm();
  const double inv_r2 = 1.0 / r2;
  const double c = 3.0 * kMu0Over4Pi * inv_r2 * inv_r2 / std::sqrt(r2);
  const double mp = m.dot(p);
  std::array<Eigen::Matrix3d, 3> h;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = j; k < 3; ++k) {
        const double dij = i == j, dik = i == k, djk = j == k;
        const double value =
            m[i] * djk + m[j] * dik + m[k] * dij -
            5.0 * inv_r2 *
                (m[i] * p[j] * p[k] + m[j] * p[i] * p[k] + m[k] * p[i] * p[j] +
                 mp * (dij * p[k] + dik * p[j] + djk * p[i])) +
            35.0 * mp * p[i] * p[j] * p[k] * inv_r2 * inv_r2;
        h[i](j, k) = h[i](k, j) = c * value;
      }
    }
  }
  return h;
}

}  // namespace capsim::magnetics
