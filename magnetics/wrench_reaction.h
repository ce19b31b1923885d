#pragma once
// Newton's third law for the magnetic wrench, for any of the models in magnetics/wrench.h.
// Two magnets in each other's static fields conserve total linear and angular momentum, so with
// p = p_c - p_a and (f, tau_c) the wrench on the capsule (torque about its magnet centre), the
// torques about a common point O sum to zero: tau_c + (p_c - O) x f + tau_a + (p_a - O) x (-f) = 0.
// With O = p_a the EPM feels force -f and torque tau_a = -tau_c - p x f about the EPM centre.
// (Tested for kExact against the sheet integral over the EPM in the capsule's field, and for
// kDipole against the swapped dipole formula.) The physics world applies it to the EPM's body.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "magnetics/wrench.h"

namespace capsim::magnetics {

// Wrench on the EPM: force (N, W) and torque about the EPM centre (N m, W).
inline Wrench CalcReactionOnEpm(const Eigen::Vector3d& p, const Wrench& on_capsule) {
  return Wrench{-on_capsule.force, -on_capsule.torque - p.cross(on_capsule.force)};
}

}  // namespace capsim::magnetics
