#pragma once
// Small conversions and the cross-product matrix shared by the tether's articulated solve, joint
// springs and soft contacts (Eigen <-> Bullet, double precision: BT_USE_DOUBLE_PRECISION).
#include <Eigen/Core>
#include <bullet/LinearMath/btTransform.h>

#include "common/skew.h"  // [v]x: Skew(v) w = v x w

namespace capsim::tether {

inline Eigen::Vector3d ToEigenVector(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// The rotation part of a Bullet transform (frame to world, as Bullet stores it).
inline Eigen::Matrix3d ToEigenRotation(const btTransform& T) {
  Eigen::Matrix3d R;
  const btMatrix3x3& B = T.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = B[i][j];
  return R;
}

}  // namespace capsim::tether
