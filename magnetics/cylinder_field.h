#pragma once
// Exact flux density of an axially magnetized cylinder (Derby & Olbert 2010, Caciagli et al. 2018),
// with its first and second spatial derivatives. Frame E: origin at the magnet centre, +Ez along the
// magnetization. Everywhere except on the two edge rings (rho = R, |z| = L/2), inside included
// (B = mu0 (H + M) there). Never throws, never allocates.
#include <array>

#include <Eigen/Core>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {

// True where the closed form is defined: off the edge rings by more than ~1e-12 R, finite input.
bool IsFieldDefined(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E);

// B_Q_E, T.  p_EoQ_E: position of Q from the magnet centre, in E (m).
Eigen::Vector3d CalcCylinderField(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E);

// gradB(i, j) = dB_i / dp_j, T/m, in E.
Eigen::Matrix3d CalcCylinderFieldGradient(const CylinderMagnet& magnet,
                                          const Eigen::Vector3d& p_EoQ_E);

// Field and gradient in one call (cheaper than two calls).
void CalcCylinderFieldAndGradient(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E,
                                  Eigen::Vector3d* B_Q_E, Eigen::Matrix3d* gradB_Q_E);

// Second derivatives: hessB[i](j, k) = d2 B_i / dp_j dp_k, T/m^2, in E. Also fills B and gradB.
void CalcCylinderFieldHessian(const CylinderMagnet& magnet, const Eigen::Vector3d& p_EoQ_E,
                              Eigen::Vector3d* B_Q_E, Eigen::Matrix3d* gradB_Q_E,
                              std::array<Eigen::Matrix3d, 3>* hessB_Q_E);

// Axisymmetric components at (rho >= 0, z): B_rho, B_z in T.
Eigen::Vector2d CalcCylinderFieldRhoZ(const CylinderMagnet& magnet, double rho, double z);

}  // namespace capsim::magnetics
