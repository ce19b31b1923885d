// Pose conversions for scene data. Roll-pitch-yaw as in URDF: R = Rz(yaw) Ry(pitch) Rx(roll), so a
// vector in the posed frame F maps to the parent as p_P = R p_F + position.
#include "scene/scene.h"

namespace capsim::sim {

Eigen::Isometry3d PoseSpec::ToIsometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = position;
  return X;
}

PoseSpec PoseSpec::FromIsometry(const Eigen::Isometry3d& X) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r,
  // R(1,0) = sin y cos p, R(0,0) = cos y cos p. At the gimbal lock (|cos p| ~ 0) only r -/+ y is
  // defined: put it all in the roll and set yaw to 0.
  const Eigen::Matrix3d R = X.linear();
  PoseSpec pose;
  pose.position = X.translation();
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  double roll, yaw;
  if (cp > 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    yaw = 0;
    // with cos p = 0: R(0,1) = sin p sin r - ..., use the (1,1), (1,2) entries: R(1,1) = cos r,
    // R(1,2) = -sin r (yaw = 0).
    roll = std::atan2(-R(1, 2), R(1, 1));
  }
  pose.rpy = Eigen::Vector3d(roll, pitch, yaw);
  return pose;
}

}  // namespace capsim::sim

namespace capsim::sim {

const char* BarrierShapeName(BarrierSpec::Shape shape) {
  switch (shape) {
    case BarrierSpec::Shape::kBox: return "box";
    case BarrierSpec::Shape::kSphere: return "sphere";
    case BarrierSpec::Shape::kCylinder: return "cylinder";
    case BarrierSpec::Shape::kPlane: return "plane";
    case BarrierSpec::Shape::kHull: return "hull";
    case BarrierSpec::Shape::kMesh: return "mesh";
  }
  return "?";
}

}  // namespace capsim::sim

namespace capsim::sim {

BarrierSpec DefaultFloor() {
  BarrierSpec floor;
  floor.name = "floor";
  floor.pose.position = Eigen::Vector3d(0, 0, -0.05);
  floor.size = Eigen::Vector3d(2, 2, 0.1);
  floor.friction = 0.3;
  return floor;
}

}  // namespace capsim::sim
