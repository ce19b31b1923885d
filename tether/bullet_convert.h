#pragma once
// The only place Eigen <-> Bullet conversions live (in tether/, the lowest library that links
// Bullet, for it and for sim/). Bullet is built in double precision here (bullet-float64), so every
// conversion is exact.
//
// Frames: Bullet's btTransform of a body is X_WB (body -> world), the same sense as Eigen's
// Isometry3d X_WB. Its btMultiBody::m_baseQuat is the other way round: it "rotates world points
// into the base frame", i.e. quat_BW. ToBaseQuat / FromBaseQuat name both sides.
#include <Eigen/Geometry>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btTransform.h>
#include <LinearMath/btVector3.h>

namespace capsim {

static_assert(sizeof(btScalar) == sizeof(double), "CapSim needs Bullet built with BT_USE_DOUBLE_PRECISION");

inline btVector3 ToBullet(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

// Same rotation, (x, y, z, w) order on the Bullet side.
inline btQuaternion ToBullet(const Eigen::Quaterniond& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline Eigen::Quaterniond ToEigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()); }

inline btMatrix3x3 ToBullet(const Eigen::Matrix3d& R) {
  return btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
}
inline Eigen::Matrix3d ToEigen(const btMatrix3x3& R) {
  Eigen::Matrix3d M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = R[i][j];
  return M;
}
// The rotation part of a Bullet transform (frame to world, as Bullet stores it).
inline Eigen::Matrix3d ToEigenRotation(const btTransform& T) { return ToEigen(T.getBasis()); }

// X_WB (Eigen) <-> btTransform of the same body (same sense).
inline btTransform ToBullet(const Eigen::Isometry3d& X_WB) {
  const Eigen::Matrix3d R_WB = X_WB.linear();
  const Eigen::Vector3d p_WB = X_WB.translation();
  return btTransform(ToBullet(R_WB), ToBullet(p_WB));
}
inline Eigen::Isometry3d ToEigen(const btTransform& T_WB) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = ToEigen(T_WB.getBasis());
  X.translation() = ToEigen(T_WB.getOrigin());
  return X;
}

// btMultiBody base orientation: quat_BW (world -> base) from R_WB, and back.
inline btQuaternion ToBaseQuat(const Eigen::Matrix3d& R_WB) {
  return ToBullet(Eigen::Quaterniond(R_WB)).inverse();
}
inline Eigen::Matrix3d FromBaseQuat(const btQuaternion& quat_BW) {
  return ToEigen(quat_BW.inverse()).toRotationMatrix();
}

}  // namespace capsim
