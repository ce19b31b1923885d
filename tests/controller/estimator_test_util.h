#pragma once
// Shared set-up of the estimator tests: the paper's magnets, a capsule sensor layout like the
// scenes' (two Hall triplets at (+-8, 0, +-6) mm in C, i.e. on opposite sides of the magnet and
// 12 mm apart along the heading; IMU axes = C), and an ideal SensorFrame synthesized from a true
// pose with the exact cylinder model: EPM field at each triplet plus the capsule magnet's own field
// there, the specific force of a capsule at rest and zero rate. No sim/ code: the same physics the
// sensor models of sim/ use, written out independently.
#include <Eigen/Geometry>

#include "controller/capsule_estimator.h"
#include "controller/sensor_frame.h"
#include "magnetics/cylinder_field.h"
#include "magnetics/cylinder_magnet.h"

namespace capsim::controller::test {

inline constexpr double kGravity = 9.81;

inline CapsuleEstimatorParams MakeEstimatorParams(LocalizationMethod method) {
  CapsuleEstimatorParams p;
  p.epm = magnetics::kPaperEpm;
  p.method = method;
  p.hall[0].p_CH_C = Eigen::Vector3d(0.008, 0, 0.006);
  p.hall[1].p_CH_C = Eigen::Vector3d(-0.008, 0, -0.006);
  // the second triplet is mounted rotated by pi about Cz (its x axis along -Cx)
  p.hall[1].R_CH = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (HallMount& h : p.hall) {
    // capsule magnet centred at the C origin, magnetized along Cz
    h.B_residual_H = h.R_CH.transpose() * magnetics::CalcCylinderField(magnetics::kPaperCapsule,
                                                                       h.p_CH_C);
  }
  return p;
}

// The ideal reading of a capsule at rest with orientation R_WC and its C origin (= magnet centre)
// at p_WC, under an EPM at X_WE.
inline SensorFrame SynthesizeFrame(const CapsuleEstimatorParams& p, double time,
                                   const Eigen::Vector3d& p_WC, const Eigen::Matrix3d& R_WC,
                                   const Eigen::Isometry3d& X_WE) {
  SensorFrame f;
  f.time = time;
  for (int k = 0; k < kHallTriplets; ++k) {
    const Eigen::Vector3d p_WH = p_WC + R_WC * p.hall[k].p_CH_C;
    const Eigen::Vector3d B_W = X_WE.linear() * magnetics::CalcCylinderField(
                                                    p.epm, X_WE.inverse() * p_WH);
    const Eigen::Vector3d B_own_C =
        magnetics::CalcCylinderField(magnetics::kPaperCapsule, p.hall[k].p_CH_C - p.p_CCm_C);
    f.B_Hk[k] = p.hall[k].R_CH.transpose() * (R_WC.transpose() * B_W + B_own_C);
  }
  f.accel_I = p.R_CI.transpose() * R_WC.transpose() * Eigen::Vector3d(0, 0, kGravity);
  f.gyro_I.setZero();
  return f;
}

// EPM at p_WE with its magnetization horizontal, along -(cos yaw, sin yaw, 0): the field below it
// in its mid-plane points along +(cos yaw, sin yaw, 0), as in the scenes for yaw = 0.
inline Eigen::Isometry3d EpmPose(const Eigen::Vector3d& p_WE, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d ez = -Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  const Eigen::Vector3d ex = -Eigen::Vector3d::UnitZ();  // pointing down, toward the capsule
  X.linear().col(0) = ex;
  X.linear().col(1) = ez.cross(ex);
  X.linear().col(2) = ez;
  X.translation() = p_WE;
  return X;
}

// A horizontal capsule with heading (Cz) at yaw, rolled by roll about its heading.
inline Eigen::Matrix3d CapsuleOrientation(double yaw, double roll = 0) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

inline double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace capsim::controller::test
