#pragma once
// Both magnets finite. A uniformly magnetized cylinder is equivalent to its side-wall current sheet
// K = M x n (|K| = |M| = Br / mu0; no volume current, none on the end faces where n is parallel to
// M), so the force and torque of the EPM field on the capsule magnet are
//   f = int K x B_EPM dA,   tau = int r x (K x B_EPM) dA    (r from the capsule magnet centre)
// over its side wall, integrated on a fixed grid: Gauss-Legendre along the axis
// (MagnetPair::exact_axial_nodes) and the periodic trapezoid rule in azimuth
// (MagnetPair::exact_azimuthal_nodes), which is the Gauss rule for trigonometric polynomials and
// converges geometrically for the smooth periodic integrand.
// Accuracy of the default 3 x 8 against a converged 32 x 512 grid
// (tests/magnetics/wrench_exact_test.cc, errors scaled by |m_c| |gradB| and |m_c| |B|): at a 3.6 mm
// gap facing the EPM's end face or side wall (on its axis or in its mid-plane, any capsule heading)
// <= 5e-7; facing the EPM's edge ring, where the field varies on the scale of the gap itself, up to
// 4e-3 at 3.6 mm and 2e-5 at 20 mm. 8 x 24 reaches 1e-6 in every pose at 3.6 mm (about 8x the
// cost). The capsule shell keeps the gap
// >= 4.4 mm in practice.
// World frame; p = p_c - p_a (m). Linear in mc_hat (|M| scales with |mc_hat|, the axis is its
// direction); B_EPM is B_W(x, ma_hat) of wrench_epm_field.h. Never throws, never allocates.
// The capsule magnet must lie outside the EPM (ValidateWrenchInput). Reaction on the EPM:
// magnetics/wrench_reaction.h.
#include <Eigen/Core>

#include "magnetics/wrench.h"
#include "magnetics/wrench_gauss_legendre.h"

namespace capsim::magnetics {

inline constexpr int kMaxExactAxialNodes = kMaxGaussLegendreNodes;
inline constexpr int kMaxExactAzimuthalNodes = 1024;

// Force (N) and torque about the capsule magnet centre (N m) on the capsule magnet. Node counts are
// clamped to [1, kMaxExactAxialNodes] and [3, kMaxExactAzimuthalNodes].
Wrench CalcExactWrench(const MagnetPair& magnets, const Eigen::Vector3d& p,
                       const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat);

}  // namespace capsim::magnetics
