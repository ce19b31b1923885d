#pragma once
// The capsule as a point dipole m_c = |m_c| mc_hat in the exact field of the finite EPM:
//   f = grad(m_c . B) = gradB^T m_c,   tau = m_c x B                       (docs/magnetics.md)
// with B = B_W(p, ma_hat) of magnetics/wrench_epm_field.h (the exact cylinder field about the axis
// ma_hat). World frame; p = p_c - p_a (m). Never throws, never allocates. p must lie outside the
// EPM.
#include <Eigen/Core>

#include "magnetics/wrench.h"

namespace capsim::magnetics {

// N and N m (torque about the capsule magnet centre). Linear in mc_hat; ma_hat enters through the
// explicit formula B_W(p, a), so a non-unit ma_hat is evaluated consistently with J_F's ma columns.
Wrench CalcExactPointWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                            const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat);

// The wrench and J_F = d[f; tau] / d[p, ma_hat, mc_hat]. Needs the field Hessian (F_p = sum_i
// m_c,i hessB_i). J_F is derived for unit ma_hat: returns false (outputs untouched) unless
// | |ma_hat| - 1 | <= kExactPointUnitTolerance.
bool CalcExactPointWrenchAndJacobian(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                     const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                                     Wrench* wrench, WrenchJacobian* J_F);

// A normalized double vector is unit to ~1e-16; 1e-9 admits any normalized input and changes J_F
// by at most ~1e-9 relative.
inline constexpr double kExactPointUnitTolerance = 1e-9;

}  // namespace capsim::magnetics
