#pragma once
// Point-dipole flux density B = mu0/(4 pi |p|^3) (3 p^ p^T - I) m and its derivatives. Never throws.
#include <array>

#include <Eigen/Core>

namespace capsim::magnetics {

// m: dipole moment (A m^2); p: field point relative to the dipole (m, same frame). Returns T.
Eigen::Vector3d CalcDipoleField(const Eigen::Vector3d& m, const Eigen::Vector3d& p);
// gradB(i, j) = dB_i / dp_j, T/m.
Eigen::Matrix3d CalcDipoleFieldGradient(const Eigen::Vector3d& m, const Eigen::Vector3d& p);
// hessB[i](j, k) = d2 B_i / dp_j dp_k, T/m^2.
std::array<Eigen::Matrix3d, 3> CalcDipoleFieldHessian(const Eigen::Vector3d& m,
                                                      const Eigen::Vector3d& p);

}  // namespace capsim::magnetics
