#pragma once
// The capsule pressed from below against a plate by the EPM 0.1 m above it: the magnetic-statics,
// shell-shape and rolling tests' common set-up. Plate underside at z = 0.030 (5 mm thick); the
// 12 g capsule (20 mm diameter) just below it, heading +x; a one-link tether so light and soft
// (EI = GJ = 1e-7 N m^2, 1 mg) that it exerts nothing measurable on the capsule.
#include <cmath>

#include <Eigen/Geometry>

#include "scene/scene.h"

namespace capsim::sim::test_scenes {

inline Scene PressedCapsuleScene() {
  Scene s;
  BarrierSpec plate;
  plate.name = "plate";
  plate.pose.position = Eigen::Vector3d(0, 0, 0.0325);
  plate.size = Eigen::Vector3d(0.4, 0.4, 0.005);
  s.barriers.push_back(plate);
  s.capsule.mass = 0.012;
  s.capsule.initial.position = Eigen::Vector3d(0, 0, 0.0199);
  s.capsule.initial.rpy = Eigen::Vector3d(0, M_PI / 2, 0);  // heading +x
  s.tether.params.links = 1;
  s.tether.params.length = 0.01;
  s.tether.params.mass = 1e-6;
  s.tether.params.diameter = 0.002;
  s.tether.params.bending_stiffness = 1e-7;
  s.tether.params.torsional_stiffness = 1e-7;
  s.tether.params.damping = 1e-8;
  s.tether.anchor_fixed = false;
  s.tether.anchor.position = Eigen::Vector3d(-0.011 - 0.01, 0, 0.0199);
  return s;
}

// EPM centre 0.1 m above the capsule (z = 0.12, plus `offset`), magnetized along -x (Ez = -x), so
// the field at the capsule points along its heading +x.
inline Eigen::Isometry3d EpmAbove(const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
  X_WE.linear() = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_WE.translation() = Eigen::Vector3d(0, 0, 0.12) + offset;
  return X_WE;
}

}  // namespace capsim::sim::test_scenes
