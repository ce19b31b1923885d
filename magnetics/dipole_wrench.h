#pragma once
// Dipole-dipole force and torque on the capsule magnet, eqs. (13)-(14) of Taddese et al. (RSS
// 2016), and their Jacobian J_F, eqs. (29)-(35) with the T_p correction of docs/magnetics.md.
// World frame throughout; p = p_c - p_a (m); ma_hat, mc_hat are magnetization directions, treated
// as unconstrained 3-vectors (the wrench is bilinear in them), so pass unit vectors for the
// physical wrench. |m| = Br V / mu0 of each magnet. Never throws, never allocates. p must be
// nonzero.
#include <Eigen/Core>

#include "magnetics/wrench.h"

namespace capsim::magnetics {

// [f; tau] of eqs. (13)-(14): N and N m (torque about the capsule magnet centre).
Wrench CalcDipoleWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                        const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat);

// The wrench and J_F = d[f; tau] / d[p, ma_hat, mc_hat] (N/m, N; N m/m, N m). Either output may be
// null.
void CalcDipoleWrenchAndJacobian(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                 const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                                 Wrench* wrench, WrenchJacobian* J_F);

}  // namespace capsim::magnetics
