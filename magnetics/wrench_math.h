#pragma once
// Small linear-algebra helpers shared by the wrench models.
#include <Eigen/Core>

namespace capsim::magnetics {

// Skew matrix S(v): S(v) w = v x w.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace capsim::magnetics
