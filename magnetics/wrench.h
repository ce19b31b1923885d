#pragma once
// Force and torque of the EPM on the capsule magnet, three models behind one interface.
// World frame W throughout. p = p_c - p_a (EPM centre to capsule magnet centre, m); ma_hat, mc_hat:
// magnetization directions of the EPM and capsule (unit). Torque about the capsule magnet centre.
// Never throws; validate input with ValidateWrenchInput first.
#include <Eigen/Core>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {

enum class WrenchModel {
  kDipole,      // dipole-dipole, eqs. (13)-(14)
  kExactPoint,  // capsule as a point dipole in the exact EPM field: f = grad(m_c . B), tau = m_c x B
  kExact,       // both finite: K x B_EPM integrated over the capsule magnet's side-wall current sheet
};

struct MagnetPair {
  CylinderMagnet epm = kPaperEpm;
  CylinderMagnet capsule = kPaperCapsule;
  int exact_axial_nodes = 3;      // Gauss-Legendre nodes along the capsule magnet (kExact)
  int exact_azimuthal_nodes = 8;  // nodes around it (kExact)
};

struct Wrench {
  Eigen::Vector3d force;   // on the capsule, N, in W
  Eigen::Vector3d torque;  // on the capsule about its magnet centre, N m, in W
};

// J_F (6 x 9) = d[f; tau] / d[p, ma_hat, mc_hat], each m^ treated as an unconstrained 3-vector
// (eqs. 29-35 with the T_p correction of docs/magnetics.md). Rows: force then torque.
using WrenchJacobian = Eigen::Matrix<double, 6, 9>;

Wrench CalcWrench(WrenchModel model, const MagnetPair& magnets, const Eigen::Vector3d& p,
                  const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat);

// Wrench and its Jacobian together. kDipole and kExactPoint only (kExact returns false).
bool CalcWrenchAndJacobian(WrenchModel model, const MagnetPair& magnets, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                           Wrench* wrench, WrenchJacobian* J_F);

// Empty string when the input is usable, else a one-line reason naming the offending argument
// ("p: coincident magnet centres", "ma: zero vector", "epm.radius: must be > 0", ...).
const char* ValidateWrenchInput(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat);

// Parses "dipole" | "exact-point" | "exact"; false for anything else.
bool ParseWrenchModel(const char* name, WrenchModel* model);
const char* WrenchModelName(WrenchModel model);

}  // namespace capsim::magnetics
