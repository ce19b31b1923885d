#pragma once
// The cross-product matrix: Skew(v) w = v x w, i.e. S(v) of the paper's eq. (17) and [v]x of the
// tether's spatial algebra. Skew(v)^T = -Skew(v) exactly (the entries are v's components and their
// negations, no arithmetic).
#include <Eigen/Core>

namespace capsim {

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace capsim
